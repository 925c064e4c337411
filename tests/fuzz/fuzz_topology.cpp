// libFuzzer target for the topology loader: any bytes must give a valid Formation or a
// TopologyError, never a crash, hang, leak or any other exception. On success, the derived data
// must be consistent. Run: ./build.sh fuzz [SECONDS]  (see CONTRIBUTING.md#fuzzing).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "wingman/topology/formation.h"

using namespace wingman::topology;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    Formation f = parse_topology(text, "fuzz.dot");
    if (f.size() == 0 || f.size() > kMaxUavs) std::abort();
    if (f.topological_order().size() != f.size()) std::abort();
    if (f.uav(f.lead()).leader || f.uav(f.lead()).subtree_size != f.size()) std::abort();
    for (UavIndex i = 0; i < f.size(); ++i) {
      const Uav& u = f.uav(i);
      if (i != f.lead() && (!u.leader || f.uav(*u.leader).depth + 1 != u.depth)) std::abort();
      if (f.path_to_lead(i).size() != u.depth + 1) std::abort();
    }
  } catch (const TopologyError& e) {
    if (e.problems().empty()) std::abort();
  }
  return 0;
}
