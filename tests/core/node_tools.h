// tests/core/node_tools.h: the glTF checks that run under Node from
// tools/node (the Khronos validator, three.js's GLTFLoader), for the tests
// of every glTF writer.
#pragma once

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/base/atomic_file.h"

namespace saae::test {

// Node on PATH and the npm packages in tools/node, or the reason they are not there.
inline std::string node_tools_missing(const char* package) {
  if (std::system("node --version > /dev/null 2>&1") != 0) return "Node is not installed";
  const auto dir = std::filesystem::path(SAAE_SOURCE_DIR) / "tools/node/node_modules" / package;
  if (!std::filesystem::exists(dir))
    return std::string("the npm package ") + package +
           " is not in tools/node (npm install --prefix tools/node)";
  return "";
}

inline std::string run_node(const std::string& script, const std::filesystem::path& file,
                            const std::filesystem::path& out, const std::string& extra = "") {
  const std::string cmd =
      "node '" + (std::filesystem::path(SAAE_SOURCE_DIR) / "tools/node" / script).string() + "' '" +
      file.string() + "' " + extra + " > '" + out.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  const std::string text = read_file(out.string());
  INFO(cmd << "\n" << text);
  REQUIRE(rc == 0);
  return text;
}

}  // namespace saae::test
