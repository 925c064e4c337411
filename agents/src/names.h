// agents/src/names.h (private to the agent): the names of the layers below that the agent's
// sources use unqualified. Only agents/src includes it: nothing of it reaches another library.
#pragma once

#include "wingman/protocol/boundary.h"
#include "wingman/protocol/codec.h"
#include "wingman/protocol/topics.h"
#include "wingman/runtime/options.h"
#include "wingman/runtime/process.h"
#include "wingman/transport/credits.h"
#include "wingman/transport/notifier.h"
#include "wingman/transport/participant.h"

namespace wingman::agents {

using protocol::Boundary;
using protocol::Expect;
using protocol::kMaxAhead;
using protocol::kMaxBatch;
using protocol::kMaxRecordSteps;
using protocol::kMaxValues;
using protocol::SampleCodec;
using protocol::Verdict;
using protocol::check_consumed;
using protocol::check_control;
using protocol::check_records;
using protocol::check_samples;
using protocol::check_status;
using protocol::consumed_topic;
using protocol::lockstep_window;
using protocol::kMonitorReader;
using protocol::record_topic;
using protocol::sample_topic;
using protocol::status_topic;
using transport::kNotMatched;
using transport::publish_consumed;
using transport::publish_control;
using transport::publish_status;
using runtime::AgentOptions;
using runtime::Failure;
using runtime::kIdleWait;
using runtime::Stopped;
using runtime::stop_requested;
using transport::Clock;
using transport::CreditReporter;
using transport::Dds;
using transport::Notifier;
namespace dds = eprosima::fastdds::dds;

}  // namespace wingman::agents
