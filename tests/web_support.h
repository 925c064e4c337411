// tests/web_support.h: what the tests of the web pages share (web_test, editor_web_test,
// reparent_test): the paths their CMake targets define (wingman_web_test in tests/CMakeLists.txt),
// a fresh output folder, one HTTP request on a fresh loopback connection, and the check that
// Node, its packages and chromium are there (the browser tests fail without them, never skip).
#pragma once

#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace wingman::testing::web {

inline const std::filesystem::path kSource = WINGMAN_SOURCE_DIR;
inline const std::filesystem::path kWingman = WINGMAN_BIN;
inline const std::filesystem::path kBin = kWingman.parent_path();
inline const std::filesystem::path kNodeModules = WINGMAN_TEST_NODE_MODULES;
inline const std::filesystem::path kOut = WINGMAN_TEST_OUT_DIR;

/// kOut/NAME, emptied and created.
inline std::filesystem::path out_dir(const std::string& name) {
  const std::filesystem::path d = kOut / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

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

}  // namespace wingman::testing::web
