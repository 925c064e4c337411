#include "wingman/protocol/codec.h"

#include <algorithm>
#include <stdexcept>

namespace wingman::protocol {

// The IDL bounds `values` to kMaxValues doubles: a full batch of the largest airframe the scenario
// loader accepts (kMaxChannels channels of kMaxStates states and kMaxInputs inputs) fits.
static_assert(kMaxBatch * (1 + core::kMaxChannels * (core::kMaxStates + core::kMaxInputs + 1)) <= kMaxValues,
              "a full batch must fit UavSamples::values");

SampleCodec::SampleCodec(const scenario::Scenario& s) {
  for (const auto& m : s.airframes.at(s.uavs.front().airframe)) {
    nx_ += m.n();
    nu_ += m.p();
    ++nc_;
  }
  stride_ = static_cast<std::uint16_t>(1 + nx_ + nu_ + nc_);
}

std::size_t SampleCodec::max_batch(std::int64_t record_every) const {
  const auto by_records = (kMaxRecordSteps - 1) * static_cast<std::size_t>(std::max<std::int64_t>(record_every, 1));
  return std::max<std::size_t>(1, std::min(kMaxValues / stride_, by_records));
}

std::size_t lockstep_batch(const SampleCodec& codec, std::int64_t record_every, std::size_t requested) {
  const std::size_t most = codec.max_batch(record_every);
  if (requested > most)
    throw std::invalid_argument("--batch " + std::to_string(requested) + ": at most " + std::to_string(most) +
                                " steps of this scenario fit one message");
  return requested ? requested : most;
}

void SampleCodec::append(const core::Sample& in, std::vector<double>& v) const {
  v.push_back(in.t);
  v.insert(v.end(), in.x.data(), in.x.data() + in.x.size());
  v.insert(v.end(), in.u.data(), in.u.data() + in.u.size());
  v.insert(v.end(), in.gain_norm.data(), in.gain_norm.data() + in.gain_norm.size());
}

void SampleCodec::read(const std::vector<double>& v, std::size_t i, std::int64_t step,
                       core::Sample& out) const {
  if ((i + 1) * stride_ > v.size())
    throw std::invalid_argument("sample of step " + std::to_string(step) + " is missing from its message");
  const double* p = v.data() + i * stride_;
  out.step = step;
  out.t = p[0];
  out.x = Eigen::Map<const core::VectorXd>(p + 1, nx_);
  out.u = Eigen::Map<const core::VectorXd>(p + 1 + nx_, nu_);
  out.gain_norm = Eigen::Map<const core::VectorXd>(p + 1 + nx_ + nu_, nc_);
}

std::size_t SampleCodec::check(const std::string& who, std::uint16_t stride,
                               const std::vector<double>& values,
                               std::optional<std::size_t> steps) const {
  if (stride != stride_)
    throw std::invalid_argument(who + " sent " + std::to_string(stride) +
                                " values per step, expected " + std::to_string(stride_) +
                                " (1 + states + inputs + channels of the scenario's airframe)");
  if (values.size() % stride_ != 0 || (steps && values.size() != *steps * stride_))
    throw std::invalid_argument(who + " sent " + std::to_string(values.size()) +
                                " values, not whole steps of " + std::to_string(stride_));
  return values.size() / stride_;
}

std::string to_string(msg::AgentState s) {
  switch (s) {
    case msg::AGENT_STARTING: return "starting";
    case msg::AGENT_READY: return "ready";
    case msg::AGENT_RUNNING: return "running";
    case msg::AGENT_DONE: return "done";
    case msg::AGENT_FAILED: return "failed";
    case msg::AGENT_LOST: return "lost";
  }
  return "?";
}


}  // namespace wingman::protocol
