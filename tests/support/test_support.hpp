#pragma once
// Helpers for tests that use real DDS participants and real processes.
// Synchronisation is always "wait for a condition with a deadline".
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "swarmsight/runtime/component.hpp"
#include "swarmsight/runtime/dds.hpp"
#include "swarmsight/runtime/participant.hpp"
#include "swarmsight/runtime/process_group.hpp"

namespace swarmsight::testing {

/// A DDS domain id of this test process's own, so tests running in parallel
/// (ctest -j, or several checkouts' suites) never hear each other: locked for
/// the process's life (test_domain.hpp). Also exported as SWARMSIGHT_DOMAIN_ID
/// for the containers the test starts.
int unique_domain();

/// build/bin/swarmsight
std::string swarmsight_binary();
std::string source_dir();
std::string binary_dir();

/// Polls `pred` until true or the deadline; returns pred().
bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds deadline,
                std::chrono::milliseconds poll = std::chrono::milliseconds(10));

/// A participant of the test process (loopback, the test's domain).
class TestParticipant {
 public:
  explicit TestParticipant(const std::string& name = "test_probe", runtime::DdsConfig cfg = {},
                           runtime::ParticipantIdentity identity = {9999, false, "tool"});
  ~TestParticipant();
  eprosima::fastdds::dds::DomainParticipant* participant() { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() { return subscriber_; }
  runtime::TopicCache& topics() { return *topics_; }

 private:
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::unique_ptr<runtime::TopicCache> topics_;
};

/// Collects every sample of one topic.
template <class Msg>
class Probe : public eprosima::fastdds::dds::DataReaderListener {
 public:
  Probe(TestParticipant& tp, const std::string& ros_topic, runtime::QosPreset preset) : tp_(tp) {
    eprosima::fastdds::dds::TypeSupport type(new typename msgs::Traits<Msg>::PubSubType());
    auto* topic = tp.topics().get(runtime::dds_topic_name(ros_topic), type);
    reader_ = tp.subscriber()->create_datareader(topic, runtime::reader_qos(preset), this,
                                                 eprosima::fastdds::dds::StatusMask::data_available());
  }
  ~Probe() override {
    if (!reader_) return;  // creation refused (e.g. DDS Security permissions deny the topic)
    reader_->set_listener(nullptr);
    tp_.subscriber()->delete_datareader(reader_);
  }
  /// False if DDS refused to create the reader (then nothing is ever received).
  bool valid() const { return reader_ != nullptr; }
  void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
    Msg m;
    eprosima::fastdds::dds::SampleInfo si;
    while (r->take_next_sample(&m, &si) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      if (si.valid_data) {
        std::lock_guard<std::mutex> l(mu_);
        samples_.push_back(m);
      }
  }
  std::vector<Msg> samples() const {
    std::lock_guard<std::mutex> l(mu_);
    return samples_;
  }
  bool wait_for(const std::function<bool(const std::vector<Msg>&)>& pred, std::chrono::milliseconds deadline) {
    return wait_until([&] { return pred(samples()); }, deadline);
  }

 private:
  TestParticipant& tp_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  mutable std::mutex mu_;
  std::vector<Msg> samples_;
};

/// A writer for one topic.
template <class Msg>
class Injector {
 public:
  Injector(TestParticipant& tp, const std::string& ros_topic, runtime::QosPreset preset) : tp_(tp) {
    eprosima::fastdds::dds::TypeSupport type(new typename msgs::Traits<Msg>::PubSubType());
    auto* topic = tp.topics().get(runtime::dds_topic_name(ros_topic), type);
    writer_ = tp.publisher()->create_datawriter(topic, runtime::writer_qos(preset));
  }
  ~Injector() {
    if (writer_) tp_.publisher()->delete_datawriter(writer_);
  }
  /// False if DDS refused to create the writer (e.g. security permissions).
  bool valid() const { return writer_ != nullptr; }
  bool publish(const Msg& m) { return writer_ && writer_->write(const_cast<Msg*>(&m)); }
  size_t matched() const {
    if (!writer_) return 0;
    // get_matched_subscriptions() is unsupported in Fast DDS 2.9; the status is.
    eprosima::fastdds::dds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return static_cast<size_t>(st.current_count);
  }

 private:
  TestParticipant& tp_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

/// Reads a whole file ("" if missing).
std::string read_file(const std::string& path);
/// The fields of a /proc/<pid>/stat or /proc/<pid>/task/<tid>/stat file after
/// the command name (which may hold spaces): [0] is field 3 (state), [k] is
/// field k + 3 (proc(5)); empty if the file is gone or malformed.
std::vector<std::string> proc_stat_fields(const std::string& stat_path);
/// A fresh temporary directory for this test.
std::string temp_dir(const std::string& tag);

}  // namespace swarmsight::testing
