#include "app/cli/bench/bench_peer.h"

#include <array>
#include <cstdio>

#include "core/base/error.h"

namespace saae::app {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

nlohmann::json run_peer_command(const std::string& cmd) {
  const std::string full = cmd + " 2>&1";
  FILE* p = popen(full.c_str(), "r");
  if (!p) throw Error("cannot run " + cmd);
  std::string out, last;
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int rc = pclose(p);
  std::size_t pos = 0;
  while (pos < out.size()) {
    std::size_t nl = out.find('\n', pos);
    if (nl == std::string::npos) nl = out.size();
    const std::string line = out.substr(pos, nl - pos);
    if (!line.empty() && line[0] == '{') last = line;
    pos = nl + 1;
  }
  if (rc != 0 || last.empty()) throw Error("the peer failed (" + cmd + "):\n" + out);
  return nlohmann::json::parse(last);
}

}  // namespace saae::app
