// `wingman kube`: its manifests checked offline against Kubernetes' schemas (tests/kube, Node
// kubernetes-models: validate() plus unknown fields), with and without --security, --http,
// --host-network; what each pod may read (its own identity only); determinism; bad input refused
// before anything is written. Playing them for real is tests/container_test.cpp's
// (podman kube play). No DDS traffic here.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <set>

#include "test_support.h"
#include "wingman/util/process.h"

namespace fs = std::filesystem;
using wingman::testing::read;
using wingman::util::ProcessResult;
using std::chrono::seconds;

namespace {

const fs::path kSource = WINGMAN_SOURCE_DIR;
const std::string kWingman = WINGMAN_BIN;
const std::string kNode = WINGMAN_NODE;
const fs::path kNodeModules = WINGMAN_TEST_NODE_MODULES;
const fs::path kOut = WINGMAN_TEST_OUT_DIR;
const std::string kV7 = (kSource / "scenarios/v7.yaml").string();

ProcessResult run(const std::vector<std::string>& argv, seconds timeout = seconds(120)) {
  try {
    return wingman::util::run_process(argv, "", timeout);
  } catch (const std::exception& e) {
    ProcessResult r;
    r.err = e.what();
    return r;
  }
}

ProcessResult kube(std::vector<std::string> args) {
  args.insert(args.begin(), {kWingman, "kube"});
  return run(args);
}

std::string describe(const ProcessResult& r) {
  return "exit code " + std::to_string(r.exit_code) + "\n" + r.out + r.err;
}

fs::path fresh(const std::string& name) { return wingman::testing::fresh_dir(kOut / name); }

/// A security folder for v7 in the test's folder `d` (ctest runs the tests in parallel).
fs::path security_dir(const fs::path& d) {
  const ProcessResult r = run({kWingman, "security", "init", kV7, "-o", (d / "sec").string()});
  EXPECT_EQ(r.exit_code, 0) << describe(r);
  return d / "sec";
}

ProcessResult check_manifests(const std::vector<std::string>& files) {
  ::setenv("NODE_PATH", kNodeModules.c_str(), 1);  // the script lives in the source tree
  std::vector<std::string> argv = {kNode, (kSource / "tests/kube/check_manifests.js").string()};
  argv.insert(argv.end(), files.begin(), files.end());
  return run(argv);
}

std::map<std::string, YAML::Node> objects_by_name(const std::string& file) {
  std::map<std::string, YAML::Node> m;
  for (const YAML::Node& o : YAML::LoadAll(read(file)))
    m[o["kind"].as<std::string>() + "/" + o["metadata"]["name"].as<std::string>()] = o;
  return m;
}

std::string base64_decode(const std::string& in) {
  const std::string t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned v = 0;
  int bits = 0;
  for (char c : in) {
    const auto i = t.find(c);
    if (i == std::string::npos) break;
    v = (v << 6) | static_cast<unsigned>(i);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((v >> bits) & 0xff);
    }
  }
  return out;
}

}  // namespace

TEST(Kube, EveryVariantPassesKubernetesSchemasOfflineWithNoUnknownField) {
  const fs::path d = fresh("variants");
  const std::string sec = security_dir(d).string();
  const std::vector<std::pair<std::string, std::vector<std::string>>> variants = {
      {"plain", {}},
      {"static", {"--discovery", "static"}},
      {"http", {"--http", "8080", "--http-keep"}},
      {"host-network", {"--host-network"}},
      {"security", {"--security", sec}},
      {"security-hostpath", {"--security", sec, "--secrets-as", "hostpath"}},
      {"config-maps-per-pod", {"--config-maps", "per-pod"}},
      {"security-config-maps-per-pod", {"--security", sec, "--config-maps", "per-pod"}},
      {"all", {"--security", sec, "--http", "8080", "--host-network", "--stagger", "250", "--cpu-limit", "1",
               "--memory-limit", "512Mi", "--spread", "hard", "--storage-class", "standard", "--clock", "realtime"}},
  };
  std::vector<std::string> files;
  for (const auto& [name, extra] : variants) {
    std::vector<std::string> args = {kV7, "-o", (d / (name + ".yaml")).string(), "--run", "v7-" + name};
    args.insert(args.end(), extra.begin(), extra.end());
    const ProcessResult r = kube(args);
    ASSERT_EQ(r.exit_code, 0) << name << ": " << describe(r);
    files.push_back((d / (name + ".yaml")).string());
  }
  // One file per object, too.
  const ProcessResult r = kube({kV7, "-o", (d / "split/").string(), "--security", sec, "--http", "8080"});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  std::size_t split = 0;
  for (const auto& e : fs::directory_iterator(d / "split")) {
    files.push_back(e.path().string());
    ++split;
  }
  EXPECT_EQ(split, 3u /*ConfigMaps*/ + 1 + 8 /*Secrets*/ + 1 /*PVC*/ + 1 + 8 /*Services*/ + 8 /*Pods*/);
  const ProcessResult c = check_manifests(files);
  EXPECT_EQ(c.exit_code, 0) << describe(c);
  EXPECT_NE(c.out.find("ok "), std::string::npos) << c.out;

  // The checker fails on what Kubernetes refuses: an unknown field, a bad enum, a string port.
  std::string broken = read(files[0]);
  const auto at = broken.find("restartPolicy: \"Never\"");
  ASSERT_NE(at, std::string::npos);
  broken.replace(at, 22, "restartPolicy: \"Sometimes\"\n  hostNetwrk: true");
  const auto port = broken.find("containerPort: 11811");
  ASSERT_NE(port, std::string::npos);
  broken.replace(port, 20, "containerPort: \"11811\"");
  std::ofstream(d / "broken.yaml") << broken;
  const ProcessResult b = check_manifests({(d / "broken.yaml").string()});
  EXPECT_EQ(b.exit_code, 1) << describe(b);
  EXPECT_NE(b.out.find("hostNetwrk: unknown field"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("restartPolicy must be equal to one of the allowed values"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("containerPort must be integer"), std::string::npos) << b.out;
  wingman::testing::remove_if_passed(d);
}

TEST(Kube, SameInputSameBytes) {
  const fs::path d = fresh("determinism");
  const std::string sec = security_dir(d).string();
  for (const char* name : {"a.yaml", "b.yaml"}) {
    const ProcessResult r = kube({kV7, "-o", (d / name).string(), "--security", sec, "--http", "8080"});
    ASSERT_EQ(r.exit_code, 0) << describe(r);
  }
  EXPECT_TRUE(read(d / "a.yaml") == read(d / "b.yaml"));
  EXPECT_GT(read(d / "a.yaml").size(), 10000u);
  // The YAML says what the objects hold: the scenario byte for byte, as the pods read it.
  const auto objects = objects_by_name((d / "a.yaml").string());
  EXPECT_TRUE(objects.at("ConfigMap/v7-scenario")["data"]["v7.yaml"].as<std::string>() == read(kV7));
  EXPECT_TRUE(objects.at("ConfigMap/v7-topology")["data"]["v7.dot"].as<std::string>() ==
              read(kSource / "topology/v7.dot"));
  wingman::testing::remove_if_passed(d);
}

TEST(Kube, EachPodMountsOnlyItsOwnIdentity) {
  const fs::path d = fresh("identity");
  const fs::path sec = security_dir(d);
  const std::string file = (d / "kube.yaml").string();
  const ProcessResult r = kube({kV7, "-o", file, "--security", sec.string(), "--run", "v7"});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  const auto objects = objects_by_name(file);
  std::set<std::string> identity_secrets;
  for (const auto& [name, o] : objects)
    if (name.rfind("Secret/v7-id-", 0) == 0) identity_secrets.insert(o["metadata"]["name"].as<std::string>());
  EXPECT_EQ(identity_secrets.size(), 8u);  // 7 UAVs + monitor
  int uav_pods = 0;
  for (const auto& [name, o] : objects) {
    if (o["kind"].as<std::string>() != "Pod") continue;
    const std::string role = o["metadata"]["labels"]["wingman.role"].as<std::string>();
    ASSERT_TRUE(role == "uav" || role == "monitor") << name << ": no Discovery Server with --security";
    const auto command = o["spec"]["containers"][0]["command"].as<std::vector<std::string>>();
    const auto uav = std::find(command.begin(), command.end(), "--uav");
    const std::string identity = role == "monitor" ? "monitor" : "uav/" + *(uav + 1);
    // The Secrets this pod can read: through its volumes only (no env, no token).
    std::set<std::string> secrets;
    for (const auto& v : o["spec"]["volumes"]) {
      ASSERT_FALSE(v["secret"]) << name << ": identity through a projected volume only";
      ASSERT_FALSE(v["hostPath"]) << name;
      if (v["projected"])
        for (const auto& s : v["projected"]["sources"]) secrets.insert(s["secret"]["name"].as<std::string>());
    }
    EXPECT_FALSE(o["spec"]["containers"][0]["env"]) << name;
    EXPECT_FALSE(o["spec"]["automountServiceAccountToken"].as<bool>()) << name;
    const std::string own = "v7-id-" + (role == "monitor" ? std::string("monitor") : "uav-" + *(uav + 1));
    EXPECT_EQ(secrets, (std::set<std::string>{"v7-security", own})) << name;
    // Its identity Secret holds its own key, byte for byte, and no other file.
    const YAML::Node data = objects.at("Secret/" + own)["data"];
    EXPECT_EQ(data.size(), 3u) << own;
    EXPECT_TRUE(base64_decode(data["key.pem"].as<std::string>()) == read(sec / identity / "key.pem")) << own;
    EXPECT_TRUE(base64_decode(data["cert.pem"].as<std::string>()) == read(sec / identity / "cert.pem")) << own;
    if (role == "uav") ++uav_pods;
  }
  EXPECT_EQ(uav_pods, 7);
  // The shared Secret: the CA's certificate and the governance, never the CA's key.
  const YAML::Node shared = objects.at("Secret/v7-security")["data"];
  EXPECT_EQ(shared.size(), 2u);
  EXPECT_TRUE(shared["ca.pem"] && shared["governance.p7s"]);
  EXPECT_EQ(read(file).find(read(sec / "private/ca-key.pem").substr(40, 40)), std::string::npos);
  wingman::testing::remove_if_passed(d);
}

TEST(Kube, ServicesReachTheDiscoveryServerAndTheDashboard) {
  const fs::path d = fresh("services");
  const std::string file = (d / "kube.yaml").string();
  const ProcessResult r = kube({kV7, "-o", file, "--run", "v7", "--http", "8080", "--stagger", "100"});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  const auto objects = objects_by_name(file);
  const YAML::Node ds = objects.at("Service/v7-discovery");
  EXPECT_EQ(ds["spec"]["ports"][0]["protocol"].as<std::string>(), "UDP");
  EXPECT_EQ(ds["spec"]["selector"]["wingman.role"].as<std::string>(), "discovery-server");
  EXPECT_EQ(objects.at("Pod/v7-discovery")["metadata"]["labels"]["wingman.role"].as<std::string>(), "discovery-server");
  const YAML::Node dash = objects.at("Service/v7-dashboard");
  EXPECT_EQ(dash["spec"]["ports"][0]["port"].as<int>(), 8080);
  EXPECT_EQ(dash["spec"]["ports"][0]["targetPort"].as<std::string>(), "http");
  const YAML::Node monitor = objects.at("Pod/v7-monitor");
  for (const auto& kv : dash["spec"]["selector"])
    EXPECT_EQ(monitor["metadata"]["labels"][kv.first.as<std::string>()].as<std::string>(), kv.second.as<std::string>());
  const YAML::Node main = monitor["spec"]["containers"][0];
  EXPECT_EQ(main["ports"][0]["name"].as<std::string>(), "http");
  EXPECT_EQ(main["ports"][0]["containerPort"].as<int>(), 8080);
  const auto command = main["command"].as<std::vector<std::string>>();
  EXPECT_NE(std::find(command.begin(), command.end(), "0.0.0.0:8080"), command.end());
  // Agents: the server by name (waiting for it), UDP only, staggered in topological order,
  // non-root.
  std::set<std::string> delays;
  for (const auto& [name, o] : objects) {
    if (o["kind"].as<std::string>() != "Pod" || o["metadata"]["labels"]["wingman.role"].as<std::string>() != "uav")
      continue;
    const auto c = o["spec"]["containers"][0]["command"].as<std::vector<std::string>>();
    EXPECT_EQ(*(std::find(c.begin(), c.end(), "--discovery-server") + 1), "v7-discovery:11811") << name;
    EXPECT_EQ(*(std::find(c.begin(), c.end(), "--transport") + 1), "udp") << name;
    EXPECT_EQ(c[0], "/bin/sh");
    // The agent waits for the server's name itself, at most the start timeout.
    EXPECT_EQ(*(std::find(c.begin(), c.end(), "--resolve-timeout") + 1),
              *(std::find(c.begin(), c.end(), "--start-timeout") + 1)) << name;
    EXPECT_EQ(c[1], "/opt/wingman/start.sh") << name;
    delays.insert(c[2]);
    EXPECT_EQ(o["spec"]["restartPolicy"].as<std::string>(), "Never");
    EXPECT_TRUE(o["spec"]["securityContext"]["runAsNonRoot"].as<bool>());
    EXPECT_FALSE(o["spec"]["containers"][0]["securityContext"]["allowPrivilegeEscalation"].as<bool>());
    EXPECT_TRUE(o["spec"]["topologySpreadConstraints"]) << name;
    EXPECT_TRUE(o["spec"]["containers"][0]["resources"]["requests"]["cpu"]) << name;
  }
  EXPECT_EQ(delays, (std::set<std::string>{"0", "0.100", "0.200", "0.300", "0.400", "0.500", "0.600"}));
  wingman::testing::remove_if_passed(d);
}

TEST(Kube, BadInputIsRefusedBeforeAnythingIsWritten) {
  const fs::path d = fresh("bad");
  const std::string out = (d / "kube.yaml").string();
  const std::string sec = security_dir(d).string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{kV7, "--cpu-request", "lots"}, "--cpu-request lots"},
      {{kV7, "--memory-limit", "12 Mi"}, "--memory-limit"},
      {{kV7, "--records-size", "-1Gi"}, "--records-size"},
      {{kV7, "--stagger", "30000", "--start-timeout", "60"}, "--stagger 30000"},
      {{kV7, "--security", sec, "--discovery", "server"}, "cannot secure a Discovery Server"},
      {{kV7, "--secrets-as", "hostpath"}, "--secrets-as hostpath needs --security"},
      {{kV7, "--http-keep"}, "--http-keep needs --http"},
      {{kV7, "--run=_v7"}, "--run"},
      {{kV7, "--run", "a-very-long-run-id-that-cannot-prefix-kubernetes-object-names"}, "63"},
      {{kV7, "--uid", "0"}, "--uid"},
      {{kV7, "--spread", "everywhere"}, "--spread"},
      {{kV7, "--image", ""}, "--image"},
      {{(kSource / "tests/scenario/bad/bad_unit.yaml").string()}, "bad_unit.yaml"},
      {{(d / "missing.yaml").string()}, "missing.yaml"},
  };
  for (const auto& [args, says] : cases) {
    std::vector<std::string> a = args;
    a.insert(a.end(), {"-o", out});
    const ProcessResult r = kube(a);
    EXPECT_NE(r.exit_code, 0) << args.back() << ": " << describe(r);
    EXPECT_NE(r.exit_code, -1) << describe(r);
    EXPECT_NE(r.err.find(says), std::string::npos) << "expected '" << says << "' in: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << args.back() << " wrote " << out;
  }
  wingman::testing::remove_if_passed(d);
}
