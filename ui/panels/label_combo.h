// ui/panels/label_combo.h: a combo box over label names, shared by the
// Generate and Sequence panels.
#pragma once

#include <string>
#include <vector>

namespace saae::ui {

// A combo over `names` selecting `index` (clamped into range first); true
// when the user picked another entry. `full_width` stretches it to the
// window's width. Shows nothing and returns false without names.
bool label_combo(const char* id, const std::vector<std::string>& names, int& index,
                 bool full_width = false);

}  // namespace saae::ui
