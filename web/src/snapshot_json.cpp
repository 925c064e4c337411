#include "snapshot_json.h"

#include <array>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>

namespace wingman::web::detail {

namespace {

void append_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  out.append(buf.data(), r.ptr);
}

void append_string(std::string& out, const std::string& s) {
  out += nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void append_key(std::string& out, const char* key) {
  out += '"';
  out += key;
  out += "\":";
}

void append_array(std::string& out, const char* key, const std::vector<double>& v) {
  append_key(out, key);
  out += '[';
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k) out += ',';
    append_number(out, v[k]);
  }
  out += "],";
}

bool same(const UavSnapshot& a, const UavSnapshot& b) {
  return a.id == b.id && a.leader == b.leader && a.status == b.status && a.has_data == b.has_data &&
         a.x == b.x && a.u == b.u && a.gain_norm == b.gain_norm && a.error == b.error &&
         a.error_norm == b.error_norm && a.converged == b.converged;
}

}  // namespace

std::string uav_json(const UavSnapshot& u) {
  std::string out = "{";
  out.reserve(64 + 24 * (u.x.size() + u.u.size() + u.gain_norm.size() + u.error.size()));
  append_key(out, "id");
  append_string(out, u.id);
  out += ',';
  append_key(out, "leader");
  append_string(out, u.leader);
  out += ',';
  append_key(out, "status");
  append_string(out, u.status);
  out += ',';
  if (u.has_data) {
    append_array(out, "x", u.x);
    append_array(out, "u", u.u);
    append_array(out, "g", u.gain_norm);
    if (!u.error.empty()) {
      append_array(out, "e", u.error);
      append_key(out, "en");
      append_number(out, u.error_norm);
      out += u.converged ? ",\"c\":true," : ",\"c\":false,";
    }
  }
  out += u.has_data ? "\"has_data\":true}" : "\"has_data\":false}";
  return out;
}

const std::string& SnapshotJson::write(const Snapshot& sn, bool keep_serving) {
  kept_.resize(sn.uavs.size());
  rewritten_ = 0;
  std::size_t bytes = 0;
  for (std::size_t i = 0; i < sn.uavs.size(); ++i) {
    Kept& k = kept_[i];
    if (k.json.empty() || !same(k.u, sn.uavs[i])) {
      k.u = sn.uavs[i];
      k.json = uav_json(k.u);
      ++rewritten_;
    }
    bytes += k.json.size() + 1;
  }
  out_.clear();
  out_.reserve(256 + bytes);
  out_ += R"({"type":"snapshot","status":)";
  append_string(out_, sn.status);
  out_ += ",\"mode\":";
  append_string(out_, sn.mode);
  out_ += ",\"step\":" + std::to_string(sn.step) + ",\"steps\":" + std::to_string(sn.steps) + ",\"t\":";
  append_number(out_, sn.t);
  out_ += ",\"wall_s\":";
  append_number(out_, sn.wall_s);
  out_ += ",\"rtf\":";
  append_number(out_, sn.rtf);
  out_ += keep_serving ? ",\"keep_serving\":true" : ",\"keep_serving\":false";
  out_ += ",\"uavs\":[";
  for (std::size_t i = 0; i < kept_.size(); ++i) {
    if (i) out_ += ',';
    out_ += kept_[i].json;
  }
  out_ += "]}";
  return out_;
}

}  // namespace wingman::web::detail
