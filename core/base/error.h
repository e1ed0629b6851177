// core/base/error.h: the one exception type of the core.
//
// Every function of core/ that can fail on user input throws saae::Error with
// a message meant for a person: it names the file (and, for text formats, the
// line and column) and says what is wrong. Callers at the edge (the command
// line, the studio) print it; nothing in core prints on its own.
#pragma once

#include <stdexcept>
#include <string>

namespace saae {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace saae
