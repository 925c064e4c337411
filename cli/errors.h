// How the CLI reports an error: one "error: ..." line per problem on stderr (a TopologyError
// carries several, each with its file and line).
#pragma once

#include <exception>
#include <iostream>

#include "wingman/topology/formation.h"

namespace wingman::cli {

inline void print_error(const std::exception& e) {
  if (const auto* t = dynamic_cast<const topology::TopologyError*>(&e)) {
    for (const auto& p : t->problems()) std::cerr << "error: " << p.to_string() << '\n';
    return;
  }
  std::cerr << "error: " << e.what() << '\n';
}

}  // namespace wingman::cli
