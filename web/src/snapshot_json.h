// The dashboard's snapshot message (LiveServer, "snapshot" on /ws and GET /api/snapshot), written
// in proportion to what changed: each UAV's JSON object is kept from the previous call and
// rewritten only when that UAV's part of the snapshot differs. In a realtime run the monitor
// gets a UAV's records every max(100 ms, 2 ms x UAVs), so most UAVs are unchanged between two
// snapshots (every 100 ms); in lockstep every UAV changes and the cost is that of writing it
// once (docs/performance.md#dashboard-cost).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "wingman/web/live_server.h"

namespace wingman::web::detail {

/// One UAV's object of the snapshot message: {"id", "leader", "status", "has_data"} and, with
/// data, "x", "u", "g" (gain norms) and, for a follower with an error, "e", "en", "c". Numbers in
/// the shortest form that reads back to the same double, null for NaN and infinities; strings
/// as JSON with invalid UTF-8 replaced.
std::string uav_json(const UavSnapshot& u);

class SnapshotJson {
 public:
  /// The whole message for `sn`: {"type": "snapshot", "status", "mode", "step", "steps", "t",
  /// "wall_s", "rtf", "keep_serving", "uavs": [uav_json of each]}. The reference stays valid
  /// until the next call.
  const std::string& write(const Snapshot& sn, bool keep_serving);
  /// UAV objects rewritten by the last write() (the others were the previous call's).
  std::size_t rewritten() const { return rewritten_; }

 private:
  struct Kept {
    UavSnapshot u;     ///< what `json` was written from
    std::string json;  ///< uav_json(u)
  };
  std::vector<Kept> kept_;
  std::string out_;
  std::size_t rewritten_ = 0;
};

}  // namespace wingman::web::detail
