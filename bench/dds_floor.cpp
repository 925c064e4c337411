// wingman_dds_floor: the messaging floor under wingman's distributed runs. Two processes (this
// one and a copy of itself it starts with --echo) on wingman's own DDS layer: the same
// participant settings, topic types and lockstep QoS as wingman-agent.
//
//   latency:    a one-step UavSamples message to the echo and back, N times; one-way = RTT / 2
//   throughput: full batches (kMaxBatch steps) streamed as fast as the reliable KEEP_ALL writer
//               takes them; the echo answers once it has every message
//
// Prints one line per figure. Usage:
//   wingman_dds_floor [--domain 62] [--transport udp|shm] [--round-trips 2000] [--batches 2000]
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <thread>
#include <vector>

#include "wingman/protocol/codec.h"
#include "wingman/protocol/topics.h"
#include "wingman/transport/notifier.h"
#include "wingman/transport/participant.h"
#include "wingman/util/process.h"

namespace {

using namespace wingman;
using namespace wingman::transport;
using namespace wingman::protocol;
namespace fdds = eprosima::fastdds::dds;
using Clock_t = std::chrono::steady_clock;
using RC = eprosima::fastrtps::types::ReturnCode_t;

/// `steps` steps of the Silver Fox's layout (stride 16: t, 7 states, 4 inputs, 2 gain norms).
msg::UavSamples message(const std::string& uav, std::size_t steps) {
  constexpr std::uint16_t kStride = 16;
  msg::UavSamples m;
  m.uav(uav);
  m.first_step(0);
  m.stride(kStride);
  m.values().resize(steps * kStride);
  for (std::size_t i = 0; i < m.values().size(); ++i) m.values()[i] = 0.25 * static_cast<double>(i % 7);
  return m;
}

/// Takes one message into `m`, waiting at most `timeout`. Returns whether it got one.
bool take(fdds::DataReader* r, Notifier& n, msg::UavSamples& m, std::chrono::milliseconds timeout) {
  const auto deadline = Clock_t::now() + timeout;
  fdds::SampleInfo info;
  for (;;) {
    if (r->take_next_sample(&m, &info) == RC::RETCODE_OK && info.valid_data) return true;
    if (Clock_t::now() > deadline) return false;
    n.wait_for(std::chrono::milliseconds(5));
  }
}

bool matched(fdds::DataWriter* w, fdds::DataReader* r, std::chrono::seconds timeout) {
  const auto deadline = Clock_t::now() + timeout;
  while (Clock_t::now() < deadline) {
    fdds::PublicationMatchedStatus p;
    fdds::SubscriptionMatchedStatus s;
    w->get_publication_matched_status(p);
    r->get_subscription_matched_status(s);
    if (p.current_count > 0 && s.current_count > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

/// The echo: returns every latency probe; after `batches` throughput messages, one answer.
int echo(const DdsOptions& o, int round_trips, int batches) {
  Notifier n;
  Dds dds(o, "wingman_dds_floor echo");
  auto* w = dds.sample_writer("pong", Clock::kLockstep);
  auto* r = dds.sample_reader("ping", Clock::kLockstep, &n);
  if (!matched(w, r, std::chrono::seconds(30))) return 2;
  msg::UavSamples m;
  for (int i = 0; i < round_trips; ++i) {
    if (!take(r, n, m, std::chrono::milliseconds(10000))) return 2;
    m.uav("pong");  // one instance per topic, as in a run
    if (!w->write(&m)) return 2;
  }
  for (int i = 0; i < batches; ++i)
    if (!take(r, n, m, std::chrono::milliseconds(10000))) return 2;
  msg::UavSamples done = message("pong", 1);
  if (!w->write(&done)) return 2;
  w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
  return 0;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  DdsOptions o;
  o.domain = 62;
  int round_trips = 2000, batches = 2000;
  std::size_t steps = kMaxBatch;
  bool is_echo = false;
  CLI::App app{"wingman_dds_floor: Fast DDS latency and throughput for wingman's sample type"};
  app.add_option("--domain", o.domain, "DDS domain id")->capture_default_str();
  app.add_option_function<std::string>("--transport", [&o](const std::string& v) { o.transport = parse_transport(v); }, "udp (default) or shm (shared memory + UDP)")
      ->check(CLI::IsMember({"udp", "shm"}));
  app.add_option("--round-trips", round_trips, "latency probes")->check(CLI::Range(10, 1000000))->capture_default_str();
  app.add_option("--batches", batches, "throughput messages")->check(CLI::Range(10, 1000000))->capture_default_str();
  app.add_option("--steps", steps, "steps per throughput message")->check(CLI::Range(std::size_t{1}, std::size_t{1280}))->capture_default_str();
  app.add_option("--run", o.run, "run id (default: unique)");
  app.add_option("--security", o.security_dir,
                 "DDS-Security folder for the formation lead -> ping, lead -> pong, ping <-> pong as "
                 "backups (bench/formation.sh makes it); the processes are uav/ping and uav/pong");
  app.add_flag("--echo", is_echo, "internal: be the echo process");
  CLI11_PARSE(app, argc, argv);
  o.identity = is_echo ? "uav/pong" : "uav/ping";
  if (o.run.empty()) o.run = "floor-" + std::to_string(::getpid());
  try {
    if (is_echo) return echo(o, round_trips, batches);

    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    const int child = util::spawn({self, "--echo", "--domain", std::to_string(o.domain), "--transport",
                                   to_string(o.transport), "--run", o.run, "--round-trips",
                                   std::to_string(round_trips), "--batches", std::to_string(batches),
                                   "--security", o.security_dir},
                                  "");
    int rc = 0;
    try {
      Notifier n;
      Dds dds(o, "wingman_dds_floor");
      auto* w = dds.sample_writer("ping", Clock::kLockstep);
      auto* r = dds.sample_reader("pong", Clock::kLockstep, &n);
      if (!matched(w, r, std::chrono::seconds(30))) throw std::runtime_error("the echo never matched");
      msg::UavSamples probe = message("ping", 1), back;
      std::vector<double> one_way_us;
      for (int i = 0; i < round_trips; ++i) {
        const auto t0 = Clock_t::now();
        w->write(&probe);
        if (!take(r, n, back, std::chrono::milliseconds(10000))) throw std::runtime_error("a probe was lost");
        one_way_us.push_back(std::chrono::duration<double, std::micro>(Clock_t::now() - t0).count() / 2);
      }
      msg::UavSamples batch = message("ping", steps);
      const auto t0 = Clock_t::now();
      for (int i = 0; i < batches; ++i)
        while (!w->write(&batch)) {  // the history is full: write blocked up to 100 ms; again
        }
      if (!take(r, n, back, std::chrono::milliseconds(60000))) throw std::runtime_error("no answer to the stream");
      const double secs = std::chrono::duration<double>(Clock_t::now() - t0).count();
      const double msgs = static_cast<double>(batches) / secs;
      std::printf("transport %s: one-way latency, 1-step message: median %.1f us, p99 %.1f us (%d round trips)\n",
                  to_string(o.transport).c_str(), percentile(one_way_us, 0.5), percentile(one_way_us, 0.99), round_trips);
      std::printf("transport %s: throughput, %zu-step messages: %.0f messages/s = %.2f M steps/s (%d messages in %.3f s)\n",
                  to_string(o.transport).c_str(), steps, msgs, msgs * static_cast<double>(steps) / 1e6, batches, secs);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      ::kill(child, SIGTERM);
      rc = 2;
    }
    int st = 0;
    ::waitpid(child, &st, 0);  // always reaped
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
      std::fprintf(stderr, "error: the echo %s\n", util::describe_exit(st).c_str());
      rc = 2;
    }
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
