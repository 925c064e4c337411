// tests/test_support.h: helpers the tests share: reading a file whole, a shipped scenario's text
// edited for a test, finding live processes by their arguments, and a bounded wait that always
// reaps.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace wingman::testing {

/// The whole file (empty when it cannot be read).
inline std::string read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Empty when `a` and `b` are the same text; otherwise where they first differ: the line number
/// and both lines (or which text ends first), so that a failed byte-identity check says where.
inline std::string first_difference(const std::string& a, const std::string& b) {
  if (a == b) return "";
  std::istringstream ia(a), ib(b);
  std::string la, lb;
  for (std::size_t line = 1;; ++line) {
    const bool ha = static_cast<bool>(std::getline(ia, la)), hb = static_cast<bool>(std::getline(ib, lb));
    if (!ha || !hb || la != lb)
      return "line " + std::to_string(line) + ": " + (ha ? "'" + la + "'" : "(end)") + " against " +
             (hb ? "'" + lb + "'" : "(end)");
  }
}

/// Writes `text` to `p` (replacing it) and returns `p`.
inline std::filesystem::path write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}

/// The text of SOURCE/scenarios/NAME.yaml with its topology path made absolute (so that the text
/// works from any folder) and each of `edits` (text, replacement) applied to the text's first
/// occurrence. A missing text fails the test, naming the file and the text.
inline std::string scenario_text(const std::filesystem::path& source, const std::string& name,
                                 const std::vector<std::pair<std::string, std::string>>& edits = {}) {
  const std::string file = "scenarios/" + name + ".yaml";
  std::string text = read(source / file);
  const std::string from = "topology: ../topology/";
  const auto t = text.find(from);
  EXPECT_NE(t, std::string::npos) << file << " has no '" << from << "'";
  if (t != std::string::npos) text.replace(t, from.size(), "topology: " + (source / "topology").string() + "/");
  for (const auto& [what, with] : edits) {
    const auto at = text.find(what);
    EXPECT_NE(at, std::string::npos) << file << " has no '" << what << "'";
    if (at != std::string::npos) text.replace(at, what.size(), with);
  }
  return text;
}

/// A command line: `program`, then the options every process of the run shares, then its own.
inline std::vector<std::string> command_line(const std::string& program,
                                             const std::vector<std::string>& common,
                                             const std::vector<std::string>& own) {
  std::vector<std::string> v{program};
  v.insert(v.end(), common.begin(), common.end());
  v.insert(v.end(), own.begin(), own.end());
  return v;
}

/// `dir`, emptied (whatever an earlier run of the test left) and created; returns it.
inline std::filesystem::path fresh_dir(const std::filesystem::path& dir) {
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Removes a test's folder once the test has passed; a failed test keeps it (every process's log,
/// the records) and says where.
inline void remove_if_passed(const std::filesystem::path& dir) {
  if (::testing::Test::HasFailure()) {
    std::cerr << "kept for diagnosis: " << dir.string() << '\n';
    return;
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

/// Waits (bounded, polling every 50 ms) until `file` contains `what`; false when the time is up.
inline bool wait_for_text(const std::filesystem::path& file, const std::string& what,
                          std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (read(file).find(what) == std::string::npos) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

/// Pids of live processes whose command line holds every one of `needles` as an argument.
inline std::vector<int> processes_with(const std::vector<std::string>& needles) {
  std::vector<int> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::vector<std::string> args;
    std::string cur;
    for (char c : read(e.path() / "cmdline")) {
      if (c == '\0') {
        args.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    bool all = !args.empty();
    for (const auto& n : needles) all = all && std::find(args.begin(), args.end(), n) != args.end();
    if (all) out.push_back(std::stoi(name));
  }
  return out;
}

/// Waits (bounded) for a child; kills and reaps it when the time is up. Returns its waitpid
/// status, or empty when it had to be killed.
inline std::optional<int> wait_or_kill(int pid, std::chrono::milliseconds timeout) {
  int status = 0, got = 0;
  const auto end = std::chrono::steady_clock::now() + timeout;
  while ((got = ::waitpid(pid, &status, WNOHANG)) == 0 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (got != 0) return status;
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return std::nullopt;
}

}  // namespace wingman::testing
