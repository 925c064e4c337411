// The `network:` and `events:` sections of a scenario (scenarios/README.md#faults).
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "wingman/scenario/scenario.h"
#include "yaml_reader.h"

namespace wingman::scenario {

using detail::MapReader;
using detail::Where;

namespace {

/// The default time constant of the re-synchronisation after a gap [s] (reference.h; the
/// measurements behind it: docs/performance.md#re-synchronisation).
constexpr double kResyncDefault = 5.0;

std::string num(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

/// A time given as "N steps" or as a duration ("20 ms"), as a whole number of steps >= 0.
std::int64_t steps_of(const Where& w, double dt, const char* what) {
  const std::string text = detail::scalar(w);
  std::istringstream in(text);
  double n = 0;
  std::string unit, extra;
  if (in >> n >> unit && !(in >> extra) && (unit == "steps" || unit == "step")) {
    if (!(n >= 0) || n != std::floor(n) || n > 1e9)
      w.fail(std::string("expected ") + what + " as a whole number of steps >= 0, e.g. 5 steps");
    return static_cast<std::int64_t>(n);
  }
  const double t = detail::quantity(w, "s");
  const double k = t / dt;
  if (!(t >= 0) || !(k < 1e9)) w.fail(std::string("expected ") + what + " >= 0 s");
  if (std::fabs(k - std::round(k)) > 1e-6 * std::max(1.0, k))
    w.fail(std::string("expected ") + what + " that is a whole number of steps dt = " +
           num(dt * 1e3) + " ms (e.g. 20 ms or 5 steps)");
  return std::llround(k);
}

topology::UavIndex uav_of(const Scenario& s, const Where& w) {
  const std::string id = detail::scalar(w);
  const auto i = s.formation.find(id);
  if (!i) w.fail("no UAV '" + id + "' in the topology " + s.topology_path);
  return *i;
}

/// "A -> B" (spaces optional) as (from, to).
std::pair<topology::UavIndex, topology::UavIndex> link_of(const Scenario& s, const Where& w,
                                                          const std::string& text) {
  const auto arrow = text.find("->");
  if (arrow == std::string::npos) w.fail("expected a link 'LEADER -> FOLLOWER', got '" + text + "'");
  auto trim = [](std::string x) {
    x.erase(0, x.find_first_not_of(" \t"));
    x.erase(x.find_last_not_of(" \t") + 1);
    return x;
  };
  const std::string a = trim(text.substr(0, arrow)), b = trim(text.substr(arrow + 2));
  const auto from = s.formation.find(a), to = s.formation.find(b);
  if (!from) w.fail("no UAV '" + a + "' in the topology " + s.topology_path);
  if (!to) w.fail("no UAV '" + b + "' in the topology " + s.topology_path);
  return {*from, *to};
}

bool is_edge(const Scenario& s, topology::UavIndex from, topology::UavIndex to) {
  const auto& u = s.formation.uav(to);
  return u.leader == from || std::find(u.backups.begin(), u.backups.end(), from) != u.backups.end();
}

LinkSpec read_link(const Where& w, double dt, const LinkSpec& base, std::uint64_t* seed,
                   bool top) {
  LinkSpec l = base;
  MapReader r = top ? MapReader(w, {"delay", "loss", "seed", "links", "leader_timeout",
                                    "stale_after", "no_leader", "predict", "resync"})
                    : MapReader(w, {"delay", "loss"});
  if (r.has("delay")) l.delay = steps_of(r.get("delay"), dt, "a delay");
  if (r.has("loss")) {
    l.loss = detail::number(r.get("loss"));
    if (!(l.loss >= 0 && l.loss < 1)) r.get("loss").fail("expected a loss probability in [0, 1)");
  }
  if (seed && r.has("seed")) {
    const long long v = detail::integer(r.get("seed"));
    if (v < 0) r.get("seed").fail("expected a seed >= 0");
    *seed = static_cast<std::uint64_t>(v);
  }
  return l;
}

}  // namespace

void read_faults(Scenario& s, const Where& network, const std::vector<Where>& event_lists) {
  Faults& f = s.faults;
  f.configured = network.node && !network.node.IsNull();
  for (const Where& events : event_lists)
    f.configured = f.configured || (events.node && !events.node.IsNull());
  f.stale_after = std::max<std::int64_t>(1, std::llround(0.25 / s.dt));
  f.leader_timeout = std::max<std::int64_t>(2, std::llround(1.0 / s.dt));
  f.resync_steps = std::max<std::int64_t>(1, std::llround(kResyncDefault / s.dt));
  const bool has_net = network.node && !network.node.IsNull();
  std::optional<MapReader> net;
  if (has_net) {
    f.defaults = read_link(network, s.dt, LinkSpec{}, &f.seed, true);
    net.emplace(network, std::initializer_list<const char*>{"delay", "loss", "seed", "links",
                                                            "leader_timeout", "stale_after",
                                                            "no_leader", "predict", "resync"});
    if (net->has("stale_after")) {
      f.stale_after = steps_of(net->get("stale_after"), s.dt, "a bound");
      if (f.stale_after < 1) net->get("stale_after").fail("expected a bound of at least one step");
    }
    if (net->has("leader_timeout")) {
      f.leader_timeout = steps_of(net->get("leader_timeout"), s.dt, "a timeout");
      if (f.leader_timeout < 1) net->get("leader_timeout").fail("expected a timeout of at least one step");
    }
    if (net->has("resync")) {
      const Where rw = net->get("resync");
      if (detail::scalar(rw) == "off") {
        f.resync_steps = 0;
      } else {
        f.resync_steps = steps_of(rw, s.dt, "a time constant");
        if (f.resync_steps < 1) rw.fail("expected a time constant of at least one step, or off");
      }
    }
    if (net->has("no_leader")) {
      const std::string p = detail::scalar(net->get("no_leader"));
      if (p == "grandparent") f.no_leader = NoLeaderPolicy::kGrandparent;
      else if (p == "hold") f.no_leader = NoLeaderPolicy::kHold;
      else if (p == "end") f.no_leader = NoLeaderPolicy::kEnd;
      else net->get("no_leader").fail("expected grandparent, hold or end");
    }
    if (net->has("predict")) {
      const std::string p = detail::scalar(net->get("predict"));
      if (p == "model") f.predict = Predict::kModel;
      else if (p == "hold") f.predict = Predict::kHold;
      else net->get("predict").fail("expected model or hold, got '" + p + "'");
    }
  }

  // Events, validated in time order against the formation as it is then.
  std::set<std::pair<topology::UavIndex, topology::UavIndex>> switch_links;
  bool any_events = false;
  for (const Where& events : event_lists) {
    if (!events.node || events.node.IsNull()) continue;
    any_events = true;
    if (!events.node.IsSequence())
      events.fail("expected a list of events, e.g. - {at: 20 s, lost: tail}");
    for (std::size_t k = 0; k < events.node.size(); ++k) {
      const Where ew = events.item(k, events.node[k]);
      MapReader e(ew, {"at", "lost", "cut", "restore", "switch", "to", "by"});
      FaultEvent ev;
      ev.where = *ew.file + ":" + std::to_string(ew.line()) + ": " + ew.path;
      const Where at = e.get("at", true);
      const double t = detail::quantity(at, "s");
      const double kk = t / s.dt;
      if (!(t > 0 && t <= s.duration))
        at.fail("expected a time within the run, in (0, " + num(s.duration) + "] s");
      if (std::fabs(kk - std::round(kk)) > 1e-6 * std::max(1.0, kk))
        at.fail("expected a time that is a whole number of steps dt");
      ev.step = std::llround(kk);
      int kinds = 0;
      for (const char* key : {"lost", "cut", "restore", "switch"}) kinds += e.has(key);
      if (kinds != 1) ew.fail("expected exactly one of lost, cut, restore or switch");
      if (e.has("to") && !e.has("switch")) e.get("to").fail("'to' belongs to a switch event");
      if (e.has("by")) {
        if (!e.has("switch")) e.get("by").fail("'by' belongs to a switch event");
        const std::string by = detail::scalar(e.get("by"));
        if (by == "operator") ev.cause = "operator";
        else if (by != "schedule") e.get("by").fail("expected schedule (the default) or operator");
      }
      if (e.has("lost")) {
        ev.kind = FaultEvent::Kind::kLost;
        ev.uav = uav_of(s, e.get("lost"));
        if (ev.uav == s.formation.lead())
          e.get("lost").fail("the lead cannot be lost: the formation would have no reference");
      } else if (e.has("cut") || e.has("restore")) {
        const bool cut = e.has("cut");
        const Where lw = e.get(cut ? "cut" : "restore");
        const auto [from, to] = link_of(s, lw, detail::scalar(lw));
        ev.kind = cut ? FaultEvent::Kind::kCut : FaultEvent::Kind::kRestore;
        ev.uav = to;
        ev.other = from;
      } else {
        ev.kind = FaultEvent::Kind::kSwitch;
        ev.uav = uav_of(s, e.get("switch"));
        if (ev.uav == s.formation.lead()) e.get("switch").fail("the lead follows no one");
        ev.other = uav_of(s, e.get("to", true));
        if (ev.other == ev.uav) e.get("to").fail("a UAV cannot follow itself");
        switch_links.insert({ev.other, ev.uav});
      }
      f.events.push_back(ev);
    }
  }
  if (any_events) {
    std::stable_sort(f.events.begin(), f.events.end(),
                     [](const FaultEvent& a, const FaultEvent& b) { return a.step < b.step; });
    // Replay: who is lost, which links are cut, who designates whom.
    const auto n = s.formation.size();
    std::vector<std::optional<topology::UavIndex>> designated(n);
    for (topology::UavIndex i = 0; i < n; ++i) designated[i] = s.formation.uav(i).leader;
    std::vector<bool> lost(n, false);
    std::set<std::pair<topology::UavIndex, topology::UavIndex>> cut;
    auto fail = [](const FaultEvent& ev, const std::string& msg) {
      throw std::invalid_argument(ev.where + ": " + msg);
    };
    for (const auto& ev : f.events) {
      const std::string& id = s.formation.uav(ev.uav).id;
      const std::string& other = s.formation.uav(ev.other).id;
      switch (ev.kind) {
        case FaultEvent::Kind::kLost:
          if (lost[ev.uav]) fail(ev, "UAV " + id + " is already lost by then");
          lost[ev.uav] = true;
          break;
        case FaultEvent::Kind::kCut:
        case FaultEvent::Kind::kRestore: {
          const bool c = ev.kind == FaultEvent::Kind::kCut;
          if (!is_edge(s, ev.other, ev.uav) && !switch_links.count({ev.other, ev.uav}))
            fail(ev, "no link " + other + " -> " + id + " in the topology " + s.topology_path +
                         " (nor from a switch event)");
          if (c && cut.count({ev.other, ev.uav}))
            fail(ev, "the link " + other + " -> " + id + " is already cut by then");
          if (!c && !cut.count({ev.other, ev.uav}))
            fail(ev, "the link " + other + " -> " + id + " is not cut then; only a cut link can be restored");
          if (c) cut.insert({ev.other, ev.uav});
          else cut.erase({ev.other, ev.uav});
          break;
        }
        case FaultEvent::Kind::kSwitch: {
          if (lost[ev.uav]) fail(ev, "UAV " + id + " is lost by then");
          if (lost[ev.other])
            fail(ev, "UAV " + other + " is lost by then: " + id + " would be orphaned");
          // A cycle: the new leader follows, through its designated leaders, the switching UAV.
          std::optional<topology::UavIndex> up = ev.other;
          for (std::size_t hops = 0; up && hops <= n; ++hops, up = designated[*up])
            if (*up == ev.uav)
              fail(ev, "switching " + id + " to " + other + " would make a cycle (" + other +
                           " follows " + id + ")");
          designated[ev.uav] = ev.other;
          break;
        }
      }
    }
  }

  if (has_net && net->has("links")) {
    MapReader links(net->get("links"));
    for (const auto& key : links.keys()) {
      const Where lw = links.get(key);
      const auto [from, to] = link_of(s, lw, key);
      if (!is_edge(s, from, to) && !switch_links.count({from, to}))
        lw.fail("no link " + s.formation.uav(from).id + " -> " + s.formation.uav(to).id +
                " in the topology " + s.topology_path + " (nor from a switch event)");
      f.links[{from, to}] = read_link(lw, s.dt, f.defaults, nullptr, false);
    }
  }
  std::int64_t max_delay = f.defaults.delay;
  for (const auto& [k, l] : f.links) max_delay = std::max(max_delay, l.delay);
  if (has_net) {
    if (f.stale_after <= max_delay)
      (net->has("stale_after") ? net->get("stale_after") : network)
          .fail("the stale-data bound (" + std::to_string(f.stale_after) +
                " steps) must exceed the largest link delay (" + std::to_string(max_delay) +
                " steps): every sample would be stale");
    if (f.leader_timeout < f.stale_after)
      (net->has("leader_timeout") ? net->get("leader_timeout") : network)
          .fail("the leader timeout (" + std::to_string(f.leader_timeout) +
                " steps) must be at least the stale-data bound (" + std::to_string(f.stale_after) +
                " steps)");
  }
}

std::vector<topology::UavIndex> leader_candidates(const Scenario& s, topology::UavIndex i,
                                                  bool grandparent_always) {
  std::vector<topology::UavIndex> out;
  const auto& u = s.formation.uav(i);
  if (!u.leader) return out;
  auto add = [&](topology::UavIndex c) {
    if (c != i && std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  };
  add(*u.leader);
  for (auto b : u.backups) add(b);
  for (const auto& ev : s.faults.events)
    if (ev.kind == FaultEvent::Kind::kSwitch && ev.uav == i) add(ev.other);
  if (!s.faults.configured && grandparent_always) {
    if (const auto g = s.formation.uav(*u.leader).leader) add(*g);
  } else if (s.faults.configured && s.faults.no_leader == NoLeaderPolicy::kGrandparent) {
    // Whatever a candidate may follow, it may hand on: the closure of the candidates' own.
    for (std::size_t k = 0; k < out.size(); ++k) {
      const auto& cu = s.formation.uav(out[k]);
      if (cu.leader) add(*cu.leader);
      for (auto b : cu.backups) add(b);
      for (const auto& ev : s.faults.events)
        if (ev.kind == FaultEvent::Kind::kSwitch && ev.uav == out[k]) add(ev.other);
    }
  }
  return out;
}

}  // namespace wingman::scenario
