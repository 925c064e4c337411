// What a monitor that joins a running formation adds (wingman-monitor --attach RUN, and the
// replacement `wingman run` starts when its monitor dies: --take-over). No DDS here.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "wingman/core/ring_queue.h"
#include "wingman/core/uav.h"
#include "wingman/runtime/options.h"
#include "wingman/sim/sim.h"
#include "wingman/transport/discovery.h"
#include "wingman/transport/participant.h"

namespace wingman::monitor {

/// The step an attached monitor's records begin at: the first recorded step at or after `floor`
/// that every queue not `absent` holds at its front, once the steps before it are dropped from
/// every queue. Every queue not absent must hold a sample; a queue may run empty (what comes
/// next for it follows the step returned). Steps in a queue increase.
std::int64_t join_step(std::vector<core::RingQueue<core::Sample>>& queues, std::int64_t floor,
                       const std::function<bool(std::size_t)>& absent);

/// The records' writer of a monitor writing to `dir`: continuing them with --take-over, none for
/// an attached read-only monitor without --out (it writes records only when asked), else
/// afresh. Creates `dir`.
std::unique_ptr<sim::TrajectoryWriter> records_writer(const scenario::Scenario& s,
                                                      const runtime::MonitorOptions& o,
                                                      const std::string& dir);

/// --take-over: the gaps `w` found in the records it continues, and the recorded steps
/// [first_missing, joined) as one more when there are any (rows of nan in `w` at first_missing
/// for those of the `uavs` UAVs `present`), into info.record_gaps.
void mark_gap(sim::TrajectoryWriter& w, sim::RunInfo& info, std::int64_t first_missing,
              std::int64_t joined, std::size_t uavs, const std::function<bool(std::size_t)>& present);

/// A read-only monitor, once joined: replaces its reliable status and control readers (reliable
/// to get the last statuses and commands of a run under way: Fast DDS sends a late joiner its
/// history only when it reads reliably) by best-effort ones, so that no agent's last status and
/// no STOP waits for a slow or dead attached monitor's acknowledgment. The old ones go once the
/// new ones have matched (at most 2 s), so that nothing is missed in between.
void read_best_effort(transport::Dds& dds, const topology::Formation& f, std::vector<transport::dds::DataReader*>& status,
                      transport::dds::DataReader*& control, transport::dds::DataReaderListener* l);

/// The participant options of an attached read-only monitor: those of the run's monitor
/// (static discovery: it meets every UAV and the launcher), but on a participant id of its own:
/// `own` (--participant-id), or -1, the first free one (the run's monitor holds its id).
transport::DdsOptions attached_participant(transport::DdsOptions o, const topology::Formation& f,
                                           int own);

/// What an attached monitor prints when it has joined: "NAME: attached to run R at step K (t =
/// ... s; realtime, domain D, read-only)\n", or with --take-over "taking over the records after
/// step T" (the last one its predecessor wrote).
std::string attached_line(const std::string& name, const runtime::MonitorOptions& o, std::int64_t joined,
                          double dt, std::int64_t through);

/// What an attached monitor prints when it leaves before the end: "detached from run R at step
/// K (t = ... s), watched from step J; the run goes on".
std::string detached_line(const std::string& run, std::int64_t joined, std::int64_t last, double dt);

}  // namespace wingman::monitor
