// Containers, for real: the image is built with podman from docker/Dockerfile, then formations run
// one container per UAV plus a monitor container, and the monitor's trajectory.csv must be
// byte-identical to `wingman sim`'s on the host.
//
// On this machine (see ../shared/docs/ENVIRONMENT.md): no Docker engine and no registry. Podman
// runs as root with the settings of a containers.conf written in the build folder (CONTAINERS_CONF,
// /etc is left alone); the base image localhost/bookworm-base is made once with debootstrap from
// the mirror apt already uses and `podman import`. The image build uses podman's layer cache.
//
// A missing prerequisite (root, podman, runc, podman-compose, debootstrap, the mirror) fails every
// test with a message saying what to install; nothing is skipped. Every wait is bounded, every
// container (and the compose network) is removed at the end, also on failure.
//
// The paper pair runs with plain `podman run`, translated from the compose file generated with
// --network host (host networking, shared IPC); the 7-UAV V runs with podman-compose from the
// compose file generated with the default bridge network, and with `podman kube play` from
// `wingman kube`'s manifests (Discovery Server by DNS name; then DDS-Security with static
// discovery by DNS names) on a user network with the dnsname plugin. Domains 50, 51, 92 and 93.
#include <gtest/gtest.h>

#include "test_support.h"

using wingman::testing::remove_if_passed;
#include <signal.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "wingman/util/process.h"

namespace fs = std::filesystem;
using wingman::util::ProcessResult;
using std::chrono::seconds;

namespace {

const fs::path kSource = WINGMAN_SOURCE_DIR;
const fs::path kWork = WINGMAN_CONTAINER_WORK_DIR;  ///< in the build folder
/// The dashboard's front-end files of this build (web/vendor.cmake), given to the image build as
/// the context web-vendor: the image needs neither npm nor node.
const fs::path kWebVendor = WINGMAN_WEB_VENDOR_DIR;
const std::string kWingman = WINGMAN_BIN;
const std::string kBase = "localhost/bookworm-base";
const std::string kImage = "localhost/wingman:ctest";

using wingman::testing::first_difference;
using wingman::testing::fresh_dir;
using wingman::testing::read;

std::string tail(const std::string& s, std::size_t n = 3000) {
  return s.size() <= n ? s : "..." + s.substr(s.size() - n);
}

/// Runs a command with a deadline; a program that cannot start gives exit_code -1 and the
/// reason in err (run_process throws for it).
ProcessResult run(const std::vector<std::string>& argv, seconds timeout) {
  try {
    return wingman::util::run_process(argv, "", timeout);
  } catch (const std::exception& e) {
    ProcessResult r;
    r.err = e.what();
    return r;
  }
}

ProcessResult podman(std::vector<std::string> args, seconds timeout = seconds(60)) {
  args.insert(args.begin(), "podman");
  return run(args, timeout);
}

std::string describe(const ProcessResult& r) {
  return (r.timed_out ? "timed out" : "exit code " + std::to_string(r.exit_code)) + "\n" +
         tail(r.out) + tail(r.err);
}

/// The mirror apt uses: the first `URIs:` line of debian.sources (deb822), else the first `deb`
/// line of sources.list. Empty when neither has one.
std::string apt_mirror() {
  std::istringstream deb822(read("/etc/apt/sources.list.d/debian.sources"));
  for (std::string line; std::getline(deb822, line);)
    if (line.rfind("URIs:", 0) == 0) {
      std::istringstream words(line.substr(5));
      std::string uri;
      words >> uri;
      return uri;
    }
  std::istringstream list(read("/etc/apt/sources.list"));
  for (std::string line; std::getline(list, line);) {
    std::istringstream words(line);
    std::string kind, uri;
    words >> kind >> uri;
    if (kind == "deb" && uri.rfind("http", 0) == 0) return uri;
  }
  return "";
}

/// Makes sure podman works and the image is built; returns what went wrong, or "" when ready.
std::string prepare() {
  if (::geteuid() != 0)
    return "the container test needs root (podman as root, debootstrap): run it as root, as CI "
           "does, or configure with -DWINGMAN_CONTAINER_TESTS=OFF";
  for (const std::vector<std::string>& probe :
       {std::vector<std::string>{"podman", "--version"}, {"runc", "--version"},
        {"podman-compose", "--version"}, {"debootstrap", "--version"}}) {
    const ProcessResult r = run(probe, seconds(30));
    if (r.exit_code != 0)
      return "'" + probe[0] + "' does not run (" + tail(r.err, 300) +
             "): install podman, runc, podman-compose and debootstrap (scripts/install-deps.sh)";
  }
  // (a) podman's settings for this machine, for this process and its children only.
  std::error_code ec;
  fs::create_directories(kWork, ec);
  const fs::path conf = kWork / "containers.conf";
  std::ofstream(conf) << "[containers]\ndefault_ulimits = []\n[engine]\ncgroup_manager = "
                         "\"cgroupfs\"\nruntime = \"runc\"\n";
  ::setenv("CONTAINERS_CONF", conf.c_str(), 1);

  // (b) The base image, made once on this machine.
  if (podman({"image", "exists", kBase}).exit_code != 0) {
    const std::string mirror = apt_mirror();
    if (mirror.empty())
      return "no Debian mirror: no URIs: line in /etc/apt/sources.list.d/debian.sources (nor a "
             "deb line in /etc/apt/sources.list)";
    const fs::path rootfs = kWork / "rootfs";
    fs::remove_all(rootfs, ec);
    std::cout << "[container] making " << kBase << ": debootstrap --variant=minbase bookworm from "
              << mirror << std::endl;
    const ProcessResult d = run({"debootstrap", "--variant=minbase", "bookworm", rootfs.string(),
                                 mirror}, seconds(900));
    if (d.exit_code != 0) {
      fs::remove_all(rootfs, ec);
      return "debootstrap from " + mirror + " failed (is the mirror reachable?): " + describe(d);
    }
    // What apt leaves behind is not needed in an image (80 MB).
    for (const char* junk : {"var/cache/apt/archives", "var/lib/apt/lists"})
      for (const auto& e : fs::directory_iterator(rootfs / junk, ec))
        if (e.is_regular_file()) fs::remove(e.path(), ec);
    const ProcessResult i = run({"bash", "-o", "pipefail", "-c",
                                 "tar -C '" + rootfs.string() + "' -c . | podman import - " + kBase},
                                seconds(300));
    fs::remove_all(rootfs, ec);
    if (i.exit_code != 0) return "podman import of the base image failed: " + describe(i);
  }

  // (c) The image, with podman's layer cache; the dashboard's files from this build.
  for (const char* name : {"uPlot.iife.min.js", "uPlot.min.css", "viz-global.js", "package-lock.json"})
    if (fs::file_size(kWebVendor / name, ec) == 0 || ec)
      return (kWebVendor / name).string() +
             " is missing or empty: the host build makes it (npm ci in web/, target wingman_web)";
  std::cout << "[container] podman build --build-context web-vendor=" << kWebVendor.string()
            << " -f docker/Dockerfile --build-arg BASE=" << kBase << " -t " << kImage << std::endl;
  const ProcessResult b =
      podman({"build", "--layers", "--build-context", "web-vendor=" + kWebVendor.string(), "-f",
              (kSource / "docker/Dockerfile").string(), "--build-arg", "BASE=" + kBase, "-t",
              kImage, kSource.string()},
             seconds(1500));
  if (b.exit_code != 0) return "podman build failed: " + describe(b);
  return "";
}

const std::string& prepared() {
  static std::once_flag once;
  static std::string problem;
  std::call_once(once, [] { problem = prepare(); });
  return problem;
}

/// A run id unique to this test process.
std::string run_id(const std::string& name) { return "ct-" + name + "-" + std::to_string(::getpid()); }

fs::path temp_dir(const std::string& name) { return fresh_dir(kWork / (name + "_" + std::to_string(::getpid()))); }

ProcessResult run_wingman(std::vector<std::string> args, seconds timeout) {
  args.insert(args.begin(), kWingman);
  return run(args, timeout);
}

std::string sim_trajectory(const std::string& scenario, const fs::path& dir) {
  const ProcessResult r =
      run_wingman({"sim", (kSource / scenario).string(), "--out", (dir / "sim").string()}, seconds(180));
  EXPECT_EQ(r.exit_code, 0) << describe(r);
  return read(dir / "sim/trajectory.csv");
}

/// Containers labelled wingman.run=<run> (running or not).
std::vector<std::string> containers_of(const std::string& run) {
  const ProcessResult r =
      podman({"ps", "-a", "--filter", "label=wingman.run=" + run, "--format", "{{.Names}}"});
  std::vector<std::string> names;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) names.push_back(line);
  return names;
}

/// Host processes whose command line has "--run <run>" (a container's processes are visible on
/// the host).
bool any_process_of(const std::string& run) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string cmd = read(e.path() / "cmdline");
    if (cmd.find(std::string("--run") + '\0' + run + '\0') != std::string::npos) return true;
  }
  return false;
}

/// Removes every container of a run (and what `extra` adds) when the test ends, however it ends.
class Cleanup {
 public:
  explicit Cleanup(std::string run) : run_(std::move(run)) {}
  Cleanup(const Cleanup&) = delete;
  Cleanup& operator=(const Cleanup&) = delete;
  void also(std::vector<std::string> podman_args) { extra_.push_back(std::move(podman_args)); }
  ~Cleanup() {
    for (const auto& a : extra_) podman(a, seconds(120));
    for (const auto& name : containers_of(run_)) podman({"rm", "-f", "-t", "2", name}, seconds(60));
  }

 private:
  std::string run_;
  std::vector<std::vector<std::string>> extra_;
};

/// `podman wait` with a deadline: the container's exit code, or -1 when it did not end in time.
int wait_for(const std::string& container, seconds timeout) {
  const ProcessResult r = podman({"wait", container}, timeout);
  if (r.exit_code != 0) return -1;
  return std::atoi(r.out.c_str());
}

std::string logs_of(const std::vector<std::string>& containers) {
  std::string all;
  for (const auto& c : containers) {
    const ProcessResult r = podman({"logs", c}, seconds(30));
    all += "--- " + c + "\n" + tail(r.out + r.err, 1500);
  }
  return all;
}

/// `podman run -d` arguments for one service of a generated compose file: the keys
/// `wingman compose` writes, each translated to its podman option. An unknown key fails.
std::vector<std::string> run_args(const std::string& name, const YAML::Node& service) {
  std::vector<std::string> a = {"run", "-d", "--name", name};
  std::vector<std::string> command;
  std::string image;
  for (const auto& kv : service) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (key == "image") {
      image = v.as<std::string>();
    } else if (key == "command") {
      for (const auto& w : v) command.push_back(w.as<std::string>());
    } else if (key == "volumes") {
      for (const auto& m : v) a.insert(a.end(), {"-v", m.as<std::string>()});
    } else if (key == "labels") {
      for (const auto& l : v) a.insert(a.end(), {"--label", l.as<std::string>()});
    } else if (key == "network_mode") {
      a.insert(a.end(), {"--network", v.as<std::string>()});
    } else if (key == "ipc") {
      a.insert(a.end(), {"--ipc", v.as<std::string>()});
    } else if (key == "user") {
      a.insert(a.end(), {"--user", v.as<std::string>()});
    } else if (key != "restart") {
      ADD_FAILURE() << "service " << name << ": no podman translation for key '" << key << "'";
    }
  }
  a.push_back(image);
  a.insert(a.end(), command.begin(), command.end());
  return a;
}

}  // namespace

TEST(Container, ImageHoldsTheBinariesAndOnlyTheirRuntime) {
  ASSERT_EQ(prepared(), "");
  // Both programs start, and every library they load (and the Discovery Server's) is there.
  const ProcessResult r = podman(
      {"run", "--rm", "--network", "none", kImage, "sh", "-c",
       "wingman-agent --help >/dev/null && wingman-monitor --help >/dev/null && "
       "ldd /usr/local/bin/wingman-agent /usr/local/bin/wingman-monitor /usr/local/bin/fast-discovery-server"},
      seconds(120));
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  EXPECT_EQ(r.out.find("not found"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("libfastrtps.so.2.9"), std::string::npos) << r.out;
  // No build tools: no compiler, no CMake, no IDL compiler, no Java, no -dev headers.
  const ProcessResult t = podman(
      {"run", "--rm", "--network", "none", kImage, "sh", "-c",
       "for p in g++ c++ cc cmake ninja fastddsgen java; do command -v $p; done; "
       "ls /usr/include/fastdds /usr/include/eigen3 2>/dev/null; true"},
      seconds(120));
  EXPECT_EQ(t.exit_code, 0) << describe(t);
  EXPECT_EQ(t.out, "") << "build tools in the runtime image";
  const ProcessResult size = podman({"image", "inspect", "-f", "{{.Size}}", kImage});
  std::cout << "[container] " << kImage << ": " << std::atoll(size.out.c_str()) / 1000000
            << " MB" << std::endl;
}

TEST(Container, PaperPairWithPodmanRunOnHostNetworkIsByteIdenticalToSim) {
  ASSERT_EQ(prepared(), "");
  const fs::path dir = temp_dir("paper");
  const std::string id = run_id("paper");
  const ProcessResult c =
      run_wingman({"compose", (kSource / "scenarios/paper.yaml").string(), "-o",
               (dir / "compose.yml").string(), "--image", kImage, "--network", "host", "--transport",
               "shm", "--domain", "50", "--run", id, "--out", (dir / "records").string(),
               "--start-timeout", "90"},
              seconds(60));
  ASSERT_EQ(c.exit_code, 0) << describe(c);
  const YAML::Node services = YAML::LoadFile((dir / "compose.yml").string())["services"];
  ASSERT_EQ(services.size(), 3u);  // lead, wing, monitor
  ASSERT_EQ(services["monitor"]["network_mode"].as<std::string>(), "host");
  ASSERT_EQ(services["monitor"]["ipc"].as<std::string>(), "host");  // shared memory needs it

  Cleanup cleanup(id);
  std::vector<std::string> names;
  for (const auto& kv : services) {
    const std::string name = id + "-" + kv.first.as<std::string>();
    const ProcessResult r = podman(run_args(name, kv.second), seconds(120));
    ASSERT_EQ(r.exit_code, 0) << name << ": " << describe(r);
    names.push_back(name);
  }
  const int monitor = wait_for(id + "-monitor", seconds(240));
  for (const auto& n : names)
    if (monitor == 0) {
      EXPECT_EQ(wait_for(n, seconds(60)), 0) << n << "\n" << logs_of({n});
    }
  ASSERT_EQ(monitor, 0) << logs_of(names);
  const ProcessResult mlog = podman({"logs", id + "-monitor"}, seconds(30));
  EXPECT_NE(mlog.out.find("converged: 1 of 1 followers"), std::string::npos) << mlog.out;
  const std::string trajectory = read(dir / "records/trajectory.csv");
  EXPECT_GT(trajectory.size(), 1000000u);
  EXPECT_EQ(first_difference(trajectory, sim_trajectory("scenarios/paper.yaml", dir)), "") << "trajectories differ";
  EXPECT_NE(read(dir / "records/summary.json").find("\"status\": \"completed\""), std::string::npos);
  remove_if_passed(dir);
}

TEST(Container, V7FormationWithPodmanComposeOnBridgeNetworkIsByteIdenticalToSim) {
  ASSERT_EQ(prepared(), "");
  const fs::path dir = temp_dir("v7");
  const std::string id = run_id("v7");
  const std::string project = "wm" + id;  // podman-compose: container <project>_<service>_1
  const std::string file = (dir / "docker-compose.yml").string();
  const ProcessResult c =
      run_wingman({"compose", (kSource / "scenarios/v7.yaml").string(), "-o", file, "--image", kImage,
               "--domain", "51", "--run", id, "--out", (dir / "records").string(),
               "--start-timeout", "90"},
              seconds(60));
  ASSERT_EQ(c.exit_code, 0) << describe(c);
  const YAML::Node services = YAML::LoadFile(file)["services"];
  ASSERT_EQ(services.size(), 8u);  // 7 UAVs + monitor
  EXPECT_FALSE(services["uav-left3"]["network_mode"]) << "bridge is the default";

  Cleanup cleanup(id);
  cleanup.also({"network", "rm", "-f", project + "_default"});
  std::vector<std::string> names;
  for (const auto& kv : services) names.push_back(project + "_" + kv.first.as<std::string>() + "_1");
  const ProcessResult up = run({"podman-compose", "-p", project, "-f", file, "up", "-d"}, seconds(300));
  ASSERT_EQ(up.exit_code, 0) << describe(up);
  const int monitor = wait_for(project + "_monitor_1", seconds(300));
  for (const auto& n : names)
    if (monitor == 0) {
      EXPECT_EQ(wait_for(n, seconds(60)), 0) << n << "\n" << logs_of({n});
    }
  ASSERT_EQ(monitor, 0) << logs_of(names);
  const ProcessResult down =
      run({"podman-compose", "-p", project, "-f", file, "down"}, seconds(120));
  EXPECT_EQ(down.exit_code, 0) << describe(down);
  EXPECT_EQ(first_difference(read(dir / "records/trajectory.csv"), sim_trajectory("scenarios/v7.yaml", dir)), "")
      << "trajectories differ";
  EXPECT_NE(read(dir / "records/summary.json").find("\"status\": \"completed\""), std::string::npos);
  remove_if_passed(dir);
}

/// Pods labelled wingman.run=<run> (what `wingman kube` generates), running or not.
std::vector<std::string> pods_of(const std::string& run) {
  const ProcessResult r =
      podman({"pod", "ps", "--filter", "label=wingman.run=" + run, "--format", "{{.Name}}"});
  std::vector<std::string> names;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) names.push_back(line);
  return names;
}

/// Volumes named <run>-...: what `podman kube play` made of a run's PVC and ConfigMaps.
std::vector<std::string> volumes_of(const std::string& run) {
  const ProcessResult r = podman({"volume", "ls", "--format", "{{.Name}}"});
  std::vector<std::string> names;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind(run + "-", 0) == 0) names.push_back(line);
  return names;
}

/// The dnsname plugin's folder of a network: its dnsmasq's configuration, hosts file and pidfile.
fs::path dnsname_dir(const std::string& network) { return fs::path("/run/containers/cni/dnsname") / network; }

/// What a `podman kube play` of `wingman kube`'s manifests makes, removed however the test ends
/// (and before it starts): the pods (a partial play is not rolled back), the volumes of the PVC
/// and of the ConfigMaps (which `podman kube down` leaves, and a later play would refuse or
/// reuse) and the user network with its DNS.
class KubeCleanup {
 public:
  KubeCleanup(std::string run, std::string file, std::string network)
      : run_(std::move(run)), file_(std::move(file)), network_(std::move(network)) {
    clean();
  }
  KubeCleanup(const KubeCleanup&) = delete;
  KubeCleanup& operator=(const KubeCleanup&) = delete;
  ~KubeCleanup() { clean(); }

 private:
  void clean() {
    podman({"kube", "down", file_}, seconds(120));
    for (const auto& pod : pods_of(run_)) podman({"pod", "rm", "-f", "-t", "2", pod}, seconds(60));
    for (const auto& volume : volumes_of(run_)) podman({"volume", "rm", "-f", volume}, seconds(60));
    podman({"network", "rm", "-f", network_}, seconds(60));
    stop_dnsmasq();
  }
  /// The dnsname plugin's dnsmasq of the network ends when the network's last container leaves
  /// it. One left running (a container whose teardown never reached the plugin leaves its name in
  /// the hosts file) would keep answering from that stale file on the next network given the same
  /// bridge and address. Stops it by the pid in its own pidfile, and removes its folder.
  void stop_dnsmasq() {
    const fs::path dir = dnsname_dir(network_);
    const std::string pid = read(dir / "pidfile");
    const int p = std::atoi(pid.c_str());
    const auto serves = [&] {
      return read("/proc/" + std::to_string(p) + "/cmdline").find((dir / "dnsmasq.conf").string()) != std::string::npos;
    };
    if (p > 1 && serves()) {
      ::kill(p, SIGTERM);
      for (int i = 0; i < 50 && serves(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string run_, file_, network_;
};

/// Networks other than `network` whose dnsname dnsmasq is running on `bridge` (the bridge and
/// address a new network gets once an earlier network is gone): it would answer, from its own
/// hosts file, the queries meant for this network's.
std::vector<std::string> other_dnsmasq_on(const std::string& bridge, const std::string& network) {
  std::vector<std::string> others;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dnsname_dir(""), ec)) {
    const std::string name = e.path().filename().string();
    if (name == network || read(e.path() / "dnsmasq.conf").find("interface=" + bridge + "\n") == std::string::npos) continue;
    const std::string pid = read(e.path() / "pidfile");
    const std::string cmd = pid.empty() ? "" : read("/proc/" + std::to_string(std::atoi(pid.c_str())) + "/cmdline");
    if (cmd.find((e.path() / "dnsmasq.conf").string()) != std::string::npos) others.push_back(name);
  }
  return others;
}

/// Plays `wingman kube` of scenarios/v7.yaml (with `extra` options) on a user network of its own
/// with DNS (dnsname): the pods find each other by name only. The monitor's records (its PVC's
/// volume) are copied to dir/records; a failure is a test failure. Removes all it made.
void play_v7(const std::string& id, int domain, const std::vector<std::string>& extra, const fs::path& dir) {
  SCOPED_TRACE("wingman kube --run " + id);
  const std::string file = (dir / "kube.yaml").string();
  std::vector<std::string> args = {"kube", (kSource / "scenarios/v7.yaml").string(), "-o", file, "--image", kImage,
                                   "--image-pull-policy", "Never", "--domain", std::to_string(domain), "--run", id,
                                   "--keep", "0", "--start-timeout", "90",
                                   // podman kube play 4.3 rewrites a shared ConfigMap's files for
                                   // every pod it plays, while the pods before read them.
                                   "--config-maps", "per-pod"};
  args.insert(args.end(), extra.begin(), extra.end());
  const ProcessResult c = run_wingman(args, seconds(60));
  ASSERT_EQ(c.exit_code, 0) << describe(c);
  // The agents are given the Discovery Server by its name only (no address in the file).
  for (const YAML::Node& o : YAML::LoadAll(read(file)))
    if (o["kind"].as<std::string>() == "Pod" && o["metadata"]["labels"]["wingman.role"].as<std::string>() == "uav") {
      const auto command = o["spec"]["containers"][0]["command"].as<std::vector<std::string>>();
      const auto ds = std::find(command.begin(), command.end(), "--discovery-server");
      const auto hosts = std::find(command.begin(), command.end(), "--hosts");
      ASSERT_TRUE(ds != command.end() || hosts != command.end()) << o["metadata"]["name"];
      if (ds != command.end()) {
        EXPECT_EQ(*(ds + 1), id + "-discovery:11811");
      }
    }
  const ProcessResult pause = run({"catatonit", "--version"}, seconds(30));
  ASSERT_EQ(pause.exit_code, 0) << "podman kube play needs catatonit for its pods' infra containers "
                                   "(scripts/install-deps.sh): " << describe(pause);
  const std::string network = id + "-net", volume = id + "-records";
  KubeCleanup cleanup(id, file, network);
  const ProcessResult net = podman({"network", "create", network}, seconds(60));
  ASSERT_EQ(net.exit_code, 0) << describe(net);
  const ProcessResult dns = podman({"network", "inspect", "-f", "{{.DNSEnabled}}", network});
  ASSERT_EQ(dns.out.substr(0, 4), "true") << "no DNS on the network (install golang-github-containernetworking-"
                                             "plugin-dnsname and dnsmasq-base): " << describe(dns);
  const ProcessResult bridge = podman({"network", "inspect", "-f", "{{.NetworkInterface}}", network});
  ASSERT_EQ(bridge.exit_code, 0) << describe(bridge);
  const std::string bridge_name = bridge.out.substr(0, bridge.out.find('\n'));
  const auto others = other_dnsmasq_on(bridge_name, network);
  ASSERT_TRUE(others.empty()) << "the dnsmasq of the network " << others.front() << " ("
                              << dnsname_dir(others.front()).string() << ") still serves the bridge " << bridge_name
                              << " this network got: it would answer for this network's names; remove what is "
                                 "left of that network";
  const ProcessResult play = podman({"kube", "play", "--network", network, file}, seconds(300));
  ASSERT_EQ(play.exit_code, 0) << describe(play);
  std::vector<std::string> containers;
  for (const auto& pod : pods_of(id)) containers.push_back(pod + "-main");
  const int monitor = wait_for(id + "-monitor-main", seconds(300));
  for (const auto& n : containers)
    if (monitor == 0 && n.find("-uav-") != std::string::npos) {
      EXPECT_EQ(wait_for(n, seconds(60)), 0) << n << "\n" << logs_of({n});
    }
  ASSERT_EQ(monitor, 0) << logs_of(containers);
  const ProcessResult mlog = podman({"logs", id + "-monitor-main"}, seconds(30));
  EXPECT_NE((mlog.out + mlog.err).find("converged: 6 of 6 followers"), std::string::npos) << mlog.out << mlog.err;
  const ProcessResult mount = podman({"volume", "inspect", "-f", "{{.Mountpoint}}", volume});
  ASSERT_EQ(mount.exit_code, 0) << describe(mount);
  const fs::path records = mount.out.substr(0, mount.out.find('\n'));
  std::error_code ec;
  fs::copy(records, dir / "records", fs::copy_options::recursive, ec);
  ASSERT_FALSE(ec) << records << ": " << ec.message();
}

TEST(Container, V7KubePlayFindsTheDiscoveryServerByNameAndIsByteIdenticalToSim) {
  ASSERT_EQ(prepared(), "");
  const fs::path dir = temp_dir("kube");
  play_v7(run_id("kube"), 92, {}, dir);
  if (::testing::Test::HasFatalFailure()) return;
  EXPECT_EQ(first_difference(read(dir / "records/trajectory.csv"), sim_trajectory("scenarios/v7.yaml", dir)), "")
      << "trajectories differ";
  EXPECT_NE(read(dir / "records/summary.json").find("\"status\": \"completed\""), std::string::npos);
  remove_if_passed(dir);
}

TEST(Container, V7KubePlaySecureWithStaticDiscoveryIsByteIdenticalToSim) {
  ASSERT_EQ(prepared(), "");
  const fs::path dir = temp_dir("kube-secure");
  // The security folder, readable by the pods' user (podman's Secret volumes are broken in 4.3:
  // the files come from the host, --secrets-as hostpath).
  const ProcessResult init = run_wingman({"security", "init", (kSource / "scenarios/v7.yaml").string(), "-o",
                                          (dir / "sec").string()}, seconds(120));
  ASSERT_EQ(init.exit_code, 0) << describe(init);
  const ProcessResult own = run({"chown", "-R", "65532:65532", (dir / "sec").string()}, seconds(30));
  ASSERT_EQ(own.exit_code, 0) << describe(own);
  play_v7(run_id("kube-secure"), 93, {"--security", (dir / "sec").string(), "--secrets-as", "hostpath"}, dir);
  if (::testing::Test::HasFatalFailure()) return;
  EXPECT_EQ(first_difference(read(dir / "records/trajectory.csv"), sim_trajectory("scenarios/v7.yaml", dir)), "")
      << "trajectories differ";
  EXPECT_NE(read(dir / "records/summary.json").find("\"status\": \"completed\""), std::string::npos);
  remove_if_passed(dir);
}

TEST(Container, NothingIsLeftBehind) {
  ASSERT_EQ(prepared(), "");
  // The Cleanup guards of the runs above have ended; nothing of theirs may remain.
  for (const std::string name : {"paper", "v7"}) {
    EXPECT_TRUE(containers_of(run_id(name)).empty()) << name;
    EXPECT_FALSE(any_process_of(run_id(name))) << name;
  }
  EXPECT_NE(podman({"network", "exists", "wm" + run_id("v7") + "_default"}).exit_code, 0);
  for (const std::string name : {"kube", "kube-secure"}) {
    const std::string run = run_id(name);
    EXPECT_TRUE(pods_of(run).empty()) << name;
    EXPECT_FALSE(any_process_of(run)) << name;
    EXPECT_TRUE(volumes_of(run).empty()) << name;
    EXPECT_NE(podman({"network", "exists", run + "-net"}).exit_code, 0) << name;
    // The dnsname plugin's dnsmasq and hosts file of that network (a dnsmasq left running would
    // answer for the next network given the same bridge).
    EXPECT_FALSE(fs::exists("/run/containers/cni/dnsname/" + run + "-net")) << name;
  }
}
