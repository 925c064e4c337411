// Static discovery: the participant ids of a run, claimed so that runs on one host never share
// ports.
#pragma once

#include <vector>

namespace wingman::launcher {

/// A block of `count` participant ids, from a multiple of kIdChunk, that no other `wingman run`
/// on this host and domain holds (a lock file per chunk of ids, held by flock for the
/// launcher's lifetime, so a run that dies frees it) and whose UDP ports are free now (nothing
/// else, e.g. processes started by hand, listens on them). Keeps the lock files' descriptors
/// open in `locks`. Throws std::runtime_error when no block fits the port range.
int claim_id_base(int domain, int count, std::vector<int>& locks);

/// Warns (stderr) when the ports of ids [base, base + count) reach into the kernel's ephemeral
/// port range, where any outgoing socket may take one.
void warn_if_ephemeral(int domain, int base, int count);

}  // namespace wingman::launcher
