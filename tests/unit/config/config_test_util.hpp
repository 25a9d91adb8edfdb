// Helpers the libs/config unit tests share: a small valid deployment's opening lines, text edits, the
// "line:col" of a piece of text computed independently of the loader, and reading a doc that must carry a
// generated table.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace focrt::config::test {

// robot, one sim bus and motor 1 on it (joint a); tests append the rest of motor 1 or more motors.
inline const std::string kDeploymentHead = R"(robot: test
buses:
  - name: bus0
    type: sim
motors:
  - id: 1
    bus: bus0
    joint: a
)";

// 1-based "line:col" of the first occurrence of `needle` in `text`.
inline std::string where(const std::string& text, const std::string& needle) {
  const std::size_t pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  int line = 1, col = 1;
  for (std::size_t i = 0; i < pos; ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return std::to_string(line) + ":" + std::to_string(col);
}

// `text` with the first `from` replaced by `to` (a failure if `from` is not there).
inline std::string replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  text.replace(pos, from.size(), to);
  return text;
}

inline std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t end = s.find('\n', start);
    out.push_back(s.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

// Checks that docs/<doc> (FOCRT_DOCS_DIR, defined by the test's CMake target) holds `table` verbatim;
// `what_to_paste` names the generator and how to print its output.
inline void expect_doc_carries(const std::string& doc, const std::string& table,
                               const std::string& what_to_paste) {
  std::ifstream in(std::string(FOCRT_DOCS_DIR) + "/" + doc);
  ASSERT_TRUE(in) << "docs/" << doc << " is missing";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find(table), std::string::npos)
      << "docs/" << doc << " is out of date: paste " << what_to_paste;
}

}  // namespace focrt::config::test
