// tests/web_support.h: what the tests of the web pages share (web_test, editor_web_test,
// reparent_test): the paths their CMake targets define (wingman_web_test in tests/CMakeLists.txt),
// a fresh output folder, one HTTP request on a fresh loopback connection, the check that Node,
// its packages and chromium are there (the browser tests fail without them, never skip), and a
// child process with its log (a run, a Node client, a browser check).
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "test_support.h"
#include "wingman/util/process.h"

namespace wingman::testing::web {

inline const std::filesystem::path kSource = WINGMAN_SOURCE_DIR;
inline const std::filesystem::path kWingman = WINGMAN_BIN;
inline const std::filesystem::path kBin = kWingman.parent_path();
inline const std::filesystem::path kNodeModules = WINGMAN_TEST_NODE_MODULES;
inline const std::filesystem::path kOut = WINGMAN_TEST_OUT_DIR;

/// kOut/NAME, emptied and created.
inline std::filesystem::path out_dir(const std::string& name) { return wingman::testing::fresh_dir(kOut / name); }

struct Reply {
  int status = 0;  ///< HTTP status
  std::string body;
};

/// One request to 127.0.0.1:PORT on a fresh connection (10 s deadline); a body is sent as JSON,
/// `authorization` (when not empty) as the Authorization header. Throws
/// boost::system::system_error when the server does not answer.
inline Reply request(std::uint16_t port, boost::beast::http::verb verb, const std::string& target,
                     const std::string& body = "", const std::string& authorization = "") {
  namespace http = boost::beast::http;
  boost::asio::io_context ioc;
  boost::beast::tcp_stream s(ioc);
  s.connect(boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), port));
  s.expires_after(std::chrono::seconds(10));
  http::request<http::string_body> req(verb, target, 11);
  req.set(http::field::host, "127.0.0.1");
  if (!body.empty()) req.set(http::field::content_type, "application/json");
  if (!authorization.empty()) req.set(http::field::authorization, authorization);
  req.body() = body;
  req.prepare_payload();
  http::write(s, req);
  boost::beast::flat_buffer b;
  http::response<http::string_body> res;
  http::read(s, b, res);
  return {static_cast<int>(res.result_int()), res.body()};
}

enum class Chromium { kNeeded, kNotNeeded };

/// NODE_PATH set for the scripts in tests/web (they live in the source tree, their packages in
/// the build tree); a fatal failure naming what installs node, a missing one of `packages` or
/// chromium otherwise (call it through ASSERT_NO_FATAL_FAILURE).
inline void require_tools(const std::vector<std::string>& packages = {"puppeteer-core"},
                          Chromium chromium = Chromium::kNeeded) {
  ::setenv("NODE_PATH", kNodeModules.c_str(), 1);
  ASSERT_TRUE(std::filesystem::exists(WINGMAN_NODE))
      << "node not found at " << WINGMAN_NODE << " (scripts/install-deps.sh installs nodejs)";
  for (const auto& p : packages) {
    ASSERT_TRUE(std::filesystem::exists(kNodeModules / p))
        << p << " missing in " << kNodeModules << " (the build runs npm ci in tests/web)";
  }
  if (chromium == Chromium::kNeeded) {
    ASSERT_TRUE(std::filesystem::exists(WINGMAN_CHROMIUM))
        << WINGMAN_CHROMIUM << " missing (scripts/install-deps.sh installs chromium)";
  }
}

/// A child process whose stdout and stderr go to a log file; killed and reaped if still running.
class Child {
 public:
  Child(const std::vector<std::string>& argv, std::filesystem::path log) : log_(std::move(log)) {
    std::filesystem::remove(log_);
    pid_ = wingman::util::spawn(argv, log_.string());
  }
  ~Child() {
    if (pid_ > 0) wingman::testing::wait_or_kill(pid_, std::chrono::milliseconds(1));
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  /// The first complete log line containing `needle`, waiting at most `timeout` (empty: none).
  std::string wait_line(const std::string& needle, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      std::istringstream in(wingman::testing::read(log_));
      for (std::string l; std::getline(in, l);)
        if (l.find(needle) != std::string::npos && !in.eof()) return l;
      if (!running() || std::chrono::steady_clock::now() > end) return "";
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  /// Whether it still runs (reaps it when it has ended).
  bool running() {
    if (pid_ <= 0) return false;
    int st = 0;
    const int r = ::waitpid(pid_, &st, WNOHANG);
    if (r == 0) return true;
    if (r == pid_) {
      status_ = st;
      exited_ = true;
    }
    pid_ = -1;
    return false;
  }
  /// Waits at most `timeout` (then kills); returns the exit code (-1: killed or signalled).
  int wait(std::chrono::milliseconds timeout) {
    if (pid_ > 0) {
      const auto st = wingman::testing::wait_or_kill(pid_, timeout);
      pid_ = -1;
      status_ = st ? *st : -1;
      exited_ = st.has_value();
    }
    return exited_ && WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }
  /// Sends SIGINT and waits as wait() does.
  int interrupt(std::chrono::milliseconds timeout) {
    if (pid_ > 0 && running()) ::kill(pid_, SIGINT);
    return wait(timeout);
  }
  std::string log() const { return wingman::testing::read(log_); }

 private:
  std::filesystem::path log_;
  int pid_ = -1;
  int status_ = 0;
  bool exited_ = false;
};

}  // namespace wingman::testing::web
