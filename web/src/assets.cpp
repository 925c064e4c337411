#include "assets.h"

namespace wingman::web::detail {

const Asset* find_asset(std::string_view path) {
  if (path == "/index.html") path = "/";
  for (const Asset& a : assets())
    if (a.path == path) return &a;
  return nullptr;
}

}  // namespace wingman::web::detail
