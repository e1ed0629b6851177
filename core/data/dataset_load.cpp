// core/data/dataset_load.cpp: the three folder layouts of core/data/dataset.h and the
// parallel loading of their clips.
//
// Sections:
//   1. small helpers (text, labels)
//   2. the three folder layouts -> a list of (file, activity, emotion)
//   3. loading
//   4. the labels of one clip, from the folder it sits in
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/base/atomic_file.h"
#include "core/formats/bvh.h"
#include "core/data/dataset.h"
#include "core/data/demo_corpus.h"
#include "core/base/error.h"
#include "core/base/parallel_for.h"

namespace saae {

namespace fs = std::filesystem;

namespace {

// ---- 1. small helpers -----------------------------------------------------

std::string trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    start = end + 1;
  }
  if (!lines.empty() && lines.back().empty()) lines.pop_back();
  return lines;
}

// Bandai label files list "dataset-1_walk"; the prefix says nothing a user
// needs, so "walk" is the label.
std::string strip_dataset_prefix(const std::string& label) {
  if (label.rfind("dataset-", 0) != 0) return label;
  size_t i = 8;
  while (i < label.size() && std::isdigit(static_cast<unsigned char>(label[i]))) ++i;
  if (i > 8 && i + 1 < label.size() && label[i] == '_') return label.substr(i + 1);
  return label;
}

bool has_bvh_extension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".bvh";
}

std::vector<fs::path> sorted_entries(const fs::path& dir, bool directories) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (directories ? entry.is_directory() : (entry.is_regular_file() && has_bvh_extension(entry.path())))
      out.push_back(entry.path());
  }
  if (ec) throw Error("cannot list " + dir.string() + ": " + ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

// Index of `name` in `list`, appending it when new (labels of first use).
int intern(std::vector<std::string>& list, const std::string& name) {
  const auto it = std::find(list.begin(), list.end(), name);
  if (it != list.end()) return static_cast<int>(it - list.begin());
  list.push_back(name);
  return static_cast<int>(list.size()) - 1;
}

// ---- 2. folder layouts ----------------------------------------------------

using Listing = DatasetListing;

// CSV fields of one line, with "double-quoted" fields that may hold commas
// and "" for a quote.
std::vector<std::string> csv_fields(const std::string& line, const std::string& where) {
  std::vector<std::string> fields;
  std::string cur;
  bool quoted = false, was_quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"' && trim(cur).empty()) {
      quoted = was_quoted = true;
      cur.clear();
    } else if (c == ',') {
      fields.push_back(was_quoted ? cur : trim(cur));
      cur.clear();
      was_quoted = false;
    } else {
      cur += c;
    }
  }
  if (quoted) throw Error(where + ": unterminated quoted field");
  fields.push_back(was_quoted ? cur : trim(cur));
  return fields;
}

Listing list_labels_csv(const fs::path& dir) {
  const fs::path csv = dir / "labels.csv";
  const std::string name = csv.string();
  std::error_code size_ec;
  const auto bytes = fs::file_size(csv, size_ec);
  if (!size_ec && bytes > kMaxLabelsCsvBytes)
    throw Error(name + ": " + std::to_string(bytes) + " bytes is larger than the " +
                std::to_string(kMaxLabelsCsvBytes >> 20) + " MiB a labels file may hold");
  const std::vector<LabelsCsvRow> rows = parse_labels_csv(read_file(name), name);
  Listing out;
  out.layout = "labels.csv";
  std::set<std::string> seen;
  for (const LabelsCsvRow& row : rows) {
    const std::string where = name + ":" + std::to_string(row.line);
    const fs::path rel(row.file);
    if (rel.is_absolute()) throw Error(where + ": '" + row.file + "' must be a path relative to " + dir.string());
    const fs::path file = dir / rel;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw Error(where + ": no such file '" + row.file + "' in " + dir.string());
    const std::string key = fs::weakly_canonical(file, ec).string();
    if (!seen.insert(key).second) throw Error(where + ": '" + row.file + "' is listed twice");
    Listing::Entry e;
    e.path = file.string();
    e.name = (rel.parent_path() / rel.stem()).generic_string();
    e.activity = intern(out.activities, row.activity);
    e.emotion = intern(out.emotions, row.emotion);
    out.entries.push_back(std::move(e));
  }
  return out;
}

std::vector<std::string> read_label_file(const fs::path& p) {
  std::vector<std::string> labels;
  for (const std::string& line : split_lines(read_file(p.string()))) {
    const std::string t = trim(line);
    if (!t.empty()) labels.push_back(strip_dataset_prefix(t));
  }
  if (labels.empty()) throw Error(p.string() + ": no labels");
  return labels;
}

Listing list_bandai(const fs::path& root) {
  Listing out;
  out.layout = "bandai";
  out.activities = read_label_file(root / "cfg" / "content_label.txt");
  out.emotions = read_label_file(root / "cfg" / "style_label.txt");
  const std::vector<fs::path> files = sorted_entries(root / "data", false);
  if (files.empty()) throw Error((root / "data").string() + ": no .bvh files");
  for (const fs::path& bvh : files) {
    fs::path json = bvh;
    json.replace_extension(".json");
    const std::string jname = json.string();
    std::error_code ec;
    if (!fs::is_regular_file(json, ec)) throw Error(jname + ": missing (the labels of " + bvh.filename().string() + ")");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_file(jname));
    } catch (const nlohmann::json::exception& e) {
      throw Error(jname + ": " + e.what());
    }
    auto index = [&](const char* key, const std::vector<std::string>& list, const char* cfg) {
      if (!j.is_object() || !j.contains(key) || !j[key].is_number_integer())
        throw Error(jname + ": expected an integer \"" + key + "\"");
      const long long v = j[key].get<long long>();
      if (v < 0 || v >= static_cast<long long>(list.size()))
        throw Error(jname + ": \"" + key + "\": " + std::to_string(v) + " is not an index into cfg/" + cfg + " (" +
                    std::to_string(list.size()) + " labels)");
      return static_cast<int>(v);
    };
    Listing::Entry e;
    e.path = bvh.string();
    e.name = bvh.stem().string();
    e.activity = index("content", out.activities, "content_label.txt");
    e.emotion = index("style", out.emotions, "style_label.txt");
    out.entries.push_back(std::move(e));
  }
  return out;
}

Listing list_folders(const fs::path& dir) {
  Listing out;
  out.layout = "folders";
  std::map<std::string, int> acts, emos;
  struct Raw {
    std::string path, name, activity, emotion;
  };
  std::vector<Raw> raw;
  for (const fs::path& a : sorted_entries(dir, true))
    for (const fs::path& e : sorted_entries(a, true))
      for (const fs::path& f : sorted_entries(e, false)) {
        raw.push_back({f.string(), (a.filename() / e.filename() / f.stem()).generic_string(),
                       a.filename().string(), e.filename().string()});
        acts[raw.back().activity] = 0;
        emos[raw.back().emotion] = 0;
      }
  for (auto& [name, index] : acts) {
    index = static_cast<int>(out.activities.size());
    out.activities.push_back(name);
  }
  for (auto& [name, index] : emos) {
    index = static_cast<int>(out.emotions.size());
    out.emotions.push_back(name);
  }
  for (Raw& r : raw) out.entries.push_back({r.path, r.name, acts[r.activity], emos[r.emotion]});
  return out;
}

bool is_bandai_root(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p / "cfg" / "content_label.txt", ec) &&
         fs::is_regular_file(p / "cfg" / "style_label.txt", ec) && fs::is_directory(p / "data", ec);
}

Listing list_dataset(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir.string() + ": not a folder");
  if (fs::exists(dir / "labels.csv", ec)) return list_labels_csv(dir);
  if (is_bandai_root(dir)) return list_bandai(dir);
  if (dir.filename() == "data" && is_bandai_root(dir.parent_path())) return list_bandai(dir.parent_path());
  const fs::path trimmed = dir.filename().empty() ? dir.parent_path() : dir;  // "x/data/" -> "x/data"
  if (trimmed.filename() == "data" && is_bandai_root(trimmed.parent_path())) return list_bandai(trimmed.parent_path());
  Listing folders = list_folders(dir);
  if (!folders.entries.empty()) return folders;
  throw Error(dir.string() +
              ": not a dataset: expected labels.csv, the Bandai Namco layout (data/*.bvh with cfg/content_label.txt "
              "and cfg/style_label.txt) or ACTIVITY/EMOTION/*.bvh folders");
}

}  // namespace

// ---- 3. loading -----------------------------------------------------------

DatasetListing list_dataset_folder(const std::string& dir) { return list_dataset(fs::path(dir)); }

std::vector<LabelsCsvRow> parse_labels_csv(std::string_view text, const std::string& name) {
  if (text.size() > kMaxLabelsCsvBytes)
    throw Error(name + ": " + std::to_string(text.size()) + " bytes is larger than the " +
                std::to_string(kMaxLabelsCsvBytes >> 20) + " MiB a labels file may hold");
  const std::vector<std::string> lines = split_lines(std::string(text));
  size_t first = 0;
  while (first < lines.size() && trim(lines[first]).empty()) ++first;
  if (first == lines.size()) throw Error(name + ": empty file, expected the header file,activity,emotion");
  {
    std::string header = trim(lines[first]);
    if (header.rfind("\xEF\xBB\xBF", 0) == 0) header = header.substr(3);  // UTF-8 byte order mark
    std::vector<std::string> h = csv_fields(header, name + ":" + std::to_string(first + 1));
    for (auto& f : h) std::transform(f.begin(), f.end(), f.begin(), [](unsigned char c) { return std::tolower(c); });
    if (h != std::vector<std::string>{"file", "activity", "emotion"})
      throw Error(name + ":" + std::to_string(first + 1) + ": expected the header file,activity,emotion, found '" +
                  trim(lines[first]) + "'");
  }
  std::vector<LabelsCsvRow> rows;
  for (size_t i = first + 1; i < lines.size(); ++i) {
    if (trim(lines[i]).empty()) continue;
    const std::string where = name + ":" + std::to_string(i + 1);
    const std::vector<std::string> f = csv_fields(lines[i], where);
    if (f.size() != 3)
      throw Error(where + ": expected 3 fields (file,activity,emotion), found " + std::to_string(f.size()));
    for (int k = 0; k < 3; ++k)
      if (f[k].empty())
        throw Error(where + ": empty " + std::string(k == 0 ? "file" : k == 1 ? "activity" : "emotion") + " field");
    rows.push_back(LabelsCsvRow{f[0], f[1], f[2], static_cast<int>(i + 1)});
  }
  if (rows.empty()) throw Error(name + ": no clips listed");
  return rows;
}

Dataset load_dataset(const std::string& dir, const DatasetOptions& options) {
  const Listing listing = list_dataset(fs::path(dir));
  const int n = static_cast<int>(listing.entries.size());
  std::vector<LabelledMotion> motions(n);
  parallel_for(n, options.threads, [&](int i) {
    const Listing::Entry& e = listing.entries[i];
    motions[i].name = e.name;
    motions[i].path = e.path;
    motions[i].activity = e.activity;
    motions[i].emotion = e.emotion;
    motions[i].motion = load_bvh(e.path).motion;
  });
  Dataset d = make_dataset(std::move(motions), listing.activities, listing.emotions, options);
  d.source = dir;
  d.layout = listing.layout;
  return d;
}

Dataset load_dataset_or_demo(const std::string& path_or_demo, const DatasetOptions& options) {
  if (path_or_demo == "demo") {
    DemoCorpusOptions demo;
    if (options.fps > 0) demo.fps = options.fps;
    return make_demo_corpus(demo, options);
  }
  return load_dataset(path_or_demo, options);
}

// ---- 4. the labels of one clip ----------------------------------------------

std::optional<ClipLabels> infer_clip_labels(const std::string& bvh_path, const std::vector<std::string>& activities,
                                            const std::vector<std::string>& emotions) {
  auto known = [&](const std::string& a, const std::string& e) {
    return std::find(activities.begin(), activities.end(), a) != activities.end() &&
           std::find(emotions.begin(), emotions.end(), e) != emotions.end();
  };
  const fs::path file(bvh_path);
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(file, ec);
  // 1. A labels.csv that lists the file, in its folder or up to two above
  // (its paths are relative to its own folder). A damaged one is no source.
  fs::path dir = canonical.parent_path();
  for (int up = 0; up < 3 && !dir.empty(); ++up, dir = dir.parent_path()) {
    if (!fs::is_regular_file(dir / "labels.csv", ec)) continue;
    try {
      const Listing l = list_labels_csv(dir);
      for (const Listing::Entry& e : l.entries) {
        if (fs::weakly_canonical(fs::path(e.path), ec) != canonical) continue;
        const std::string& a = l.activities[e.activity];
        const std::string& m = l.emotions[e.emotion];
        if (known(a, m)) return ClipLabels{a, m, (dir / "labels.csv").string()};
      }
    } catch (const Error&) {
    }
  }
  // 2. The Bandai Namco file name dataset-K_CONTENT_STYLE_TAKE.bvh (content
  // names use hyphens, so the last two underscores split style and take).
  const std::string stem = file.stem().string();
  if (file.extension() == ".bvh" && stem.rfind("dataset-", 0) == 0) {
    const std::string rest = strip_dataset_prefix(stem);
    const std::size_t take = rest.rfind('_');
    const std::size_t style = take == std::string::npos || take == 0 ? std::string::npos : rest.rfind('_', take - 1);
    if (rest != stem && style != std::string::npos && style > 0) {
      const std::string a = rest.substr(0, style);
      const std::string e = rest.substr(style + 1, take - style - 1);
      if (known(a, e)) return ClipLabels{a, e, "its Bandai Namco file name"};
    }
  }
  // 3. ACTIVITY/EMOTION/clip.bvh folders.
  const fs::path parent = canonical.parent_path();
  const std::string e = parent.filename().string(), a = parent.parent_path().filename().string();
  if (!a.empty() && !e.empty() && known(a, e)) return ClipLabels{a, e, "its folders " + a + "/" + e};
  return std::nullopt;
}

}  // namespace saae
