// wingman/transport/notifier.h: wakes a thread that waits for DDS.
#pragma once

#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <chrono>
#include <condition_variable>
#include <mutex>

namespace wingman::transport {

namespace dds = eprosima::fastdds::dds;

/// Wakes a waiting thread when DDS has data or matches change, on a reader or a writer it
/// listens to (DDS callbacks never throw). Waits on it can be long (kIdleWait): everything a
/// waiter waits for notifies it, and a timeout only bounds how late a signal or a deadline is
/// seen.
class Notifier : public dds::DataReaderListener, public dds::DataWriterListener {
 public:
  void on_data_available(dds::DataReader*) override { notify(); }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus&) override {
    notify();
  }
  void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus&) override {
    notify();
  }
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus&) override {
    notify();
  }
  void notify();
  /// Waits until notified or `timeout` passes; returns whether it was notified.
  bool wait_for(std::chrono::milliseconds timeout);

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool pending_ = false;
};

}  // namespace wingman::transport
