#include "attach.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

namespace wingman::monitor {

std::int64_t join_step(std::vector<core::RingQueue<core::Sample>>& queues, std::int64_t floor,
                       const std::function<bool(std::size_t)>& absent) {
  std::int64_t k = floor;
  for (bool settled = false; !settled;) {
    for (std::size_t i = 0; i < queues.size(); ++i)
      if (!absent(i) && !queues[i].empty()) k = std::max(k, queues[i].front().step);
    // Dropping the steps before k can leave a queue whose front is later than k (a message
    // lost on the way to a best-effort reader): then that is the step, and again.
    settled = true;
    for (std::size_t i = 0; i < queues.size(); ++i) {
      while (!queues[i].empty() && queues[i].front().step < k) queues[i].pop_front();
      if (!absent(i) && !queues[i].empty() && queues[i].front().step != k) settled = false;
    }
  }
  return k;
}

std::unique_ptr<sim::TrajectoryWriter> records_writer(const scenario::Scenario& s,
                                                      const runtime::MonitorOptions& o,
                                                      const std::string& dir) {
  if (o.attach && !o.take_over && o.out.empty()) return nullptr;
  std::filesystem::create_directories(dir);
  const std::string csv = (std::filesystem::path(dir) / "trajectory.csv").string();
  if (o.take_over) return std::make_unique<sim::TrajectoryWriter>(s, csv, sim::TrajectoryWriter::Continue{});
  return std::make_unique<sim::TrajectoryWriter>(s, csv);
}

void mark_gap(sim::TrajectoryWriter& w, sim::RunInfo& info, std::int64_t first_missing,
              std::int64_t joined, std::size_t uavs, const std::function<bool(std::size_t)>& present) {
  info.record_gaps = w.earlier_gaps();
  if (joined <= first_missing) return;
  std::vector<bool> rows(uavs);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = present(i);
  w.write_gap(first_missing, rows);
  info.record_gaps.emplace_back(first_missing, joined);
}

void read_best_effort(transport::Dds& dds, const topology::Formation& f, std::vector<transport::dds::DataReader*>& status,
                      transport::dds::DataReader*& control, transport::dds::DataReaderListener* l) {
  std::vector<transport::dds::DataReader*> fresh;
  for (topology::UavIndex i = 0; i < f.size(); ++i)
    fresh.push_back(dds.status_reader(f.uav(i).id, l, transport::Reading::kBestEffort));
  fresh.push_back(dds.control_reader(l, transport::Reading::kBestEffort));
  const auto matched = [&] {
    for (std::size_t i = 0; i < fresh.size(); ++i) {
      eprosima::fastdds::dds::SubscriptionMatchedStatus m;
      fresh[i]->get_subscription_matched_status(m);
      transport::dds::SubscriptionMatchedStatus old;
      (i < status.size() ? status[i] : control)->get_subscription_matched_status(old);
      if (m.current_count < old.current_count) return false;
    }
    return true;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!matched() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  for (auto* r : status) dds.delete_reader(r);
  dds.delete_reader(control);
  control = fresh.back();
  fresh.pop_back();
  status = std::move(fresh);
}

transport::DdsOptions attached_participant(transport::DdsOptions o, const topology::Formation& f,
                                           int own) {
  o.participant_id = -1;  // static discovery gives the monitor's id: taken by the run's monitor
  o = transport::for_participant(o, f, "monitor");
  o.participant_id = own;
  o.guid_prefix.clear();     // Fast DDS's own: the prefix the agents obey is not ours
  return o;
}

std::string attached_line(const std::string& name, const runtime::MonitorOptions& o, std::int64_t joined,
                          double dt, std::int64_t through) {
  char t[64];
  std::snprintf(t, sizeof t, "%.3f", static_cast<double>(joined) * dt);
  return name + ": attached to run " + o.dds.run + " at step " + std::to_string(joined) + " (t = " + t +
         " s; " + (o.clock == transport::Clock::kLockstep ? "lockstep" : "realtime") + ", domain " +
         std::to_string(o.dds.domain) +
         (o.take_over ? ", taking over the records after step " + std::to_string(through) : ", read-only") + ")\n";
}

std::string detached_line(const std::string& run, std::int64_t joined, std::int64_t last, double dt) {
  char text[256];
  std::snprintf(text, sizeof text,
                "detached from run %s at step %lld (t = %.3f s), watched from step %lld (t = %.3f s); "
                "the run goes on",
                run.c_str(), static_cast<long long>(last), static_cast<double>(last) * dt,
                static_cast<long long>(joined), static_cast<double>(joined) * dt);
  return text;
}

}  // namespace wingman::monitor
