// What LiveServer sends, built from the scenario and each snapshot: the formation description
// (/api/formation), the dashboard's snapshot, event and history JSON, and the Foxglove server
// info, channels and per-channel messages.
#include <array>
#include <charconv>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "http_common.h"
#include "live_server_impl.h"
#include "wingman/topology/generate.h"

namespace wingman::web {

using json = nlohmann::json;

namespace {

/// JSON text; invalid UTF-8 in a string is replaced, never thrown.
std::string text(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json named(const std::vector<std::string>& names, const std::vector<double>& v) {
  json o = json::object();
  for (std::size_t k = 0; k < names.size() && k < v.size(); ++k) o[names[k]] = v[k];
  return o;
}

json number_schema(const std::vector<std::string>& names, const std::string& what,
                   const std::vector<std::string>* units) {
  json props = json::object();
  for (std::size_t k = 0; k < names.size(); ++k) {
    json p = {{"type", "number"}};
    std::string d = what + " " + names[k];
    if (units && k < units->size()) d += " [" + (*units)[k] + "]";
    p["description"] = d;
    props[names[k]] = p;
  }
  return {{"type", "object"}, {"properties", props}, {"required", names}};
}

}  // namespace

LiveServer::Impl::Impl(const scenario::Scenario& sc, Options opt) : s(sc), o(std::move(opt)) {
  const auto& f = s.formation;
  std::vector<double> tol(static_cast<std::size_t>(s.tolerance.size()));
  for (Eigen::Index k = 0; k < s.tolerance.size(); ++k) tol[static_cast<std::size_t>(k)] = s.tolerance[k];
  json states = json::array(), inputs = json::array(), uavs = json::array();
  for (std::size_t k = 0; k < s.state_names.size(); ++k)
    states.push_back({{"name", s.state_names[k]},
                      {"unit", k < s.state_units.size() ? s.state_units[k] : ""},
                      {"tolerance", k < tol.size() ? tol[k] : 0.0}});
  for (std::size_t k = 0; k < s.input_names.size(); ++k)
    inputs.push_back({{"name", s.input_names[k]},
                      {"unit", k < s.input_units.size() ? s.input_units[k] : ""}});
  for (topology::UavIndex i = 0; i < f.size(); ++i) {
    const auto& u = f.uav(i);
    json backups = json::array();
    for (auto b : u.backups) backups.push_back(f.uav(b).id);
    if (u.leader) history_ids.push_back(u.id);
    // What it may be re-parented onto live (--http-control): what its agent subscribes to.
    json candidates = json::array();
    for (auto c : scenario::leader_candidates(s, i, true)) candidates.push_back(f.uav(c).id);
    uavs.push_back({{"id", u.id},
                    {"leader", u.leader ? json(f.uav(*u.leader).id) : json(nullptr)},
                    {"backups", backups},
                    {"candidates", candidates},
                    {"depth", u.depth}});
  }
  json order = json::array();
  for (auto i : f.topological_order()) order.push_back(f.uav(i).id);
  topology::DrawOptions draw;
  draw.title = s.name;
  formation = text(json{{"name", s.name},
                   {"scenario", s.path},
                   {"topology", s.topology_path},
                   {"dt", s.dt},
                   {"duration", s.duration},
                   {"steps", s.steps},
                   {"record_every", s.record_every},
                   {"states", states},
                   {"inputs", inputs},
                   {"channels", s.channel_names},
                   {"lead", f.uav(f.lead()).id},
                   {"uavs", uavs},
                   {"order", order},
                   {"keep_serving", o.keep_serving},
                   {"control", !o.control_token.empty() && o.on_switch != nullptr},
                   {"dot", topology::draw_dot(f, draw)}});

  // Foxglove: one channel per UAV (ids 1..n, formation order), then "formation" (n + 1).
  server_info = json{{"op", "serverInfo"},
                     {"name", "wingman-monitor " + s.name},
                     {"capabilities", json::array()},
                     {"metadata", {{"scenario", s.path}, {"formation", s.name}}},
                     {"sessionId", std::to_string(SteadyClock::now().time_since_epoch().count())}}
                    .dump();
  json channels = json::array();
  json gain_props = json::object();
  for (const auto& c : s.channel_names)
    gain_props[c] = {{"type", "number"}, {"description", "||Theta||_F of channel " + c}};
  for (topology::UavIndex i = 0; i < f.size(); ++i) {
    json props = {
        {"t", {{"type", "number"}, {"description", "sim time [s]"}}},
        {"step", {{"type", "integer"}}},
        {"leader", {{"type", "string"}, {"description", "its current leader (empty: the lead)"}}},
        {"status", {{"type", "string"}}},
        {"state", number_schema(s.state_names, "state", &s.state_units)},
        {"input", number_schema(s.input_names, "input", &s.input_units)},
        {"gain_norm", {{"type", "object"}, {"properties", gain_props}}},
    };
    if (f.uav(i).leader) {
      props["error"] = number_schema(s.state_names, "follower minus leader:", &s.state_units);
      props["error_norm"] = {{"type", "number"}, {"description", "Euclidean norm of error [SI]"}};
      props["converged"] = {{"type", "boolean"}, {"description", "every |error_i| <= tolerance_i"}};
    }
    const json schema = {{"$schema", "http://json-schema.org/draft-07/schema#"},
                         {"title", "wingman.Uav"},
                         {"type", "object"},
                         {"properties", props}};
    channels.push_back({{"id", i + 1},
                        {"topic", f.uav(i).id},
                        {"encoding", "json"},
                        {"schemaName", "wingman.Uav"},
                        {"schema", schema.dump()},
                        {"schemaEncoding", "jsonschema"}});
  }
  const json edge = {
      {"type", "object"},
      {"properties",
       {{"from", {{"type", "string"}}},
        {"to", {{"type", "string"}}},
        {"nominal", {{"type", "boolean"}, {"description", "the topology's nominal link"}}},
        {"active", {{"type", "boolean"}, {"description", "'from' is the current leader of 'to'"}}},
        {"error", number_schema(s.state_names, "to minus from:", &s.state_units)},
        {"error_norm", {{"type", "number"}}}}}};
  const json fschema = {
      {"$schema", "http://json-schema.org/draft-07/schema#"},
      {"title", "wingman.Formation"},
      {"type", "object"},
      {"properties",
       {{"t", {{"type", "number"}, {"description", "sim time [s]"}}},
        {"step", {{"type", "integer"}}},
        {"steps", {{"type", "integer"}}},
        {"status", {{"type", "string"}}},
        {"rtf", {{"type", "number"}, {"description", "sim seconds per wall second"}}},
        {"converged", {{"type", "integer"}, {"description", "followers within tolerance"}}},
        {"followers", {{"type", "integer"}}},
        {"edges", {{"type", "array"}, {"items", edge}}}}}};
  channels.push_back({{"id", f.size() + 1},
                      {"topic", "formation"},
                      {"encoding", "json"},
                      {"schemaName", "wingman.Formation"},
                      {"schema", fschema.dump()},
                      {"schemaEncoding", "jsonschema"}});
  advertise = json{{"op", "advertise"}, {"channels", channels}}.dump();
  channel_latest.resize(f.size() + 1);
  channel_fresh.assign(f.size() + 1, 1);  // nothing to send before the first snapshot

  Snapshot initial;
  initial.steps = s.steps;
  for (topology::UavIndex i = 0; i < f.size(); ++i) {
    UavSnapshot u;
    u.id = f.uav(i).id;
    u.leader = f.uav(i).leader ? f.uav(*f.uav(i).leader).id : "";
    u.status = "waiting";
    initial.uavs.push_back(u);
  }
  latest_snap = std::move(initial);

  server.listen(o.address, o.port);
}

std::string LiveServer::Impl::event_json(const Event& e) const {
  return text(json{{"type", "event"}, {"t", e.t},     {"kind", e.kind},    {"uav", e.uav},
              {"from", e.from},  {"to", e.to},   {"detail", e.detail}});
}

namespace {
/// `v` in the shortest form that reads back to the same double, or with `digits` significant
/// digits; null for NaN and infinities (JSON has no such numbers).
void append_number(std::string& out, double v, int digits = 0) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  std::array<char, 32> buf{};
  const auto r = digits > 0 ? std::to_chars(buf.data(), buf.data() + buf.size(), v,
                                            std::chars_format::general, digits)
                            : std::to_chars(buf.data(), buf.data() + buf.size(), v);
  out.append(buf.data(), r.ptr);
}
}  // namespace

std::string LiveServer::Impl::history_json() {
  std::vector<HistoryPoint> points;
  std::size_t stride = 1;
  {
    std::lock_guard<std::mutex> l(m);
    points.reserve(history.size() + 1);
    points = history;
    if (history_tail) points.push_back(*history_tail);
    stride = history_stride;
  }
  std::string out = R"({"type":"history","stride":)" + std::to_string(stride) + R"(,"ids":)" +
                    text(json(history_ids)) + R"(,"t":[)";
  out.reserve(out.size() + points.size() * (12 + 8 * history_ids.size()));
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (k) out += ',';
    append_number(out, points[k].t);
  }
  out += "],\"e\":[";
  for (std::size_t i = 0; i < history_ids.size(); ++i) {
    out += i ? ",[" : "[";
    for (std::size_t k = 0; k < points.size(); ++k) {
      if (k) out += ',';
      append_number(out, i < points[k].e.size() ? points[k].e[i] : std::nan(""), 4);
    }
    out += ']';
  }
  return out + "]}";
}

void LiveServer::Impl::ensure_channel(std::size_t c) {
  if (c >= channel_fresh.size() || channel_fresh[c]) return;
  channel_fresh[c] = 1;
  const auto& f = s.formation;
  const Snapshot& sn = latest_snap;
  // Foxglove payloads: a UAV's (channel c < n), or the formation with every edge's error (n).
  if (c < f.size()) {
    if (c >= sn.uavs.size()) return;
    const auto& u = sn.uavs[c];
    if (!u.has_data) return;
    json j = {{"t", sn.t},
              {"step", sn.step},
              {"leader", u.leader},
              {"status", u.status},
              {"state", named(s.state_names, u.x)},
              {"input", named(s.input_names, u.u)},
              {"gain_norm", named(s.channel_names, u.gain_norm)}};
    if (!u.error.empty()) {
      j["error"] = named(s.state_names, u.error);
      j["error_norm"] = u.error_norm;
      j["converged"] = u.converged;
    }
    channel_latest[c] = std::make_shared<const std::string>(text(j));
    return;
  }
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < sn.uavs.size(); ++i) index[sn.uavs[i].id] = i;
  std::size_t converged = 0, followers = 0;
  for (const auto& u : sn.uavs)
    if (!u.leader.empty()) {
      ++followers;
      converged += u.converged;
    }
  json edges = json::array();
  auto add_edge = [&](const std::string& from, std::size_t to, bool nominal) {
    const auto it = index.find(from);
    if (it == index.end() || to >= sn.uavs.size()) return;
    const auto& a = sn.uavs[it->second];
    const auto& b = sn.uavs[to];
    if (!a.has_data || !b.has_data || a.x.size() != b.x.size()) return;
    std::vector<double> e(a.x.size());
    double n2 = 0;
    for (std::size_t k = 0; k < e.size(); ++k) n2 += (e[k] = b.x[k] - a.x[k]) * e[k];
    edges.push_back({{"from", from},
                     {"to", b.id},
                     {"nominal", nominal},
                     {"active", b.leader == from},
                     {"error", named(s.state_names, e)},
                     {"error_norm", std::sqrt(n2)}});
  };
  for (topology::UavIndex i : f.topological_order()) {
    if (i >= sn.uavs.size()) continue;
    const auto& u = f.uav(i);
    bool current_listed = sn.uavs[i].leader.empty();
    if (u.leader) {
      add_edge(f.uav(*u.leader).id, i, true);
      current_listed = current_listed || f.uav(*u.leader).id == sn.uavs[i].leader;
    }
    for (auto b : u.backups) {
      add_edge(f.uav(b).id, i, false);
      current_listed = current_listed || f.uav(b).id == sn.uavs[i].leader;
    }
    if (!current_listed) add_edge(sn.uavs[i].leader, i, false);  // a leader outside the topology
  }
  channel_latest[f.size()] = std::make_shared<const std::string>(
      text(json{{"t", sn.t},
           {"step", sn.step},
           {"steps", sn.steps},
           {"status", sn.status},
           {"rtf", sn.rtf},
           {"converged", converged},
           {"followers", followers},
           {"edges", edges}}));
}

}  // namespace wingman::web
