#include "test_support.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "test_domain.hpp"

namespace swarmsight::testing {

int unique_domain() {
  static const int d = [] {
    // Starting at the pid spreads concurrent processes over the range, so
    // most take the first domain they try (test_domain.hpp).
    const auto dom = lock_free_domain(kTestDomainFirst, kTestDomainCount, static_cast<int>(getpid()));
    if (!dom)
      throw std::runtime_error("unique_domain: all " + std::to_string(kTestDomainCount) + " test domains " +
                               std::to_string(kTestDomainFirst) + ".." +
                               std::to_string(kTestDomainFirst + kTestDomainCount - 1) +
                               " are locked by running processes (" + domain_lock_path(kTestDomainFirst) + ", ...)");
    setenv("SWARMSIGHT_DOMAIN_ID", std::to_string(*dom).c_str(), 1);
    return *dom;
  }();
  return d;
}

std::string source_dir() { return SWARMSIGHT_SOURCE_DIR; }
std::string binary_dir() { return SWARMSIGHT_BINARY_DIR; }
std::string swarmsight_binary() { return binary_dir() + "/bin/swarmsight"; }

bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds deadline,
                std::chrono::milliseconds poll) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= end) return pred();
    std::this_thread::sleep_for(poll);  // polling interval of a condition, not synchronisation
  }
  return true;
}

TestParticipant::TestParticipant(const std::string& name, runtime::DdsConfig cfg,
                                 runtime::ParticipantIdentity identity) {
  cfg.domain_id = unique_domain();
  participant_ = runtime::create_participant(cfg, name, identity);
  publisher_ = participant_->create_publisher(eprosima::fastdds::dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(eprosima::fastdds::dds::SUBSCRIBER_QOS_DEFAULT);
  topics_ = std::make_unique<runtime::TopicCache>(participant_);
}

TestParticipant::~TestParticipant() {
  topics_.reset();
  participant_->delete_publisher(publisher_);
  participant_->delete_subscriber(subscriber_);
  eprosima::fastdds::dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<std::string> proc_stat_fields(const std::string& stat_path) {
  const std::string text = read_file(stat_path);
  const auto close = text.rfind(')');
  if (close == std::string::npos) return {};
  std::istringstream rest(text.substr(close + 1));
  std::vector<std::string> fields;
  for (std::string w; rest >> w;) fields.push_back(w);
  return fields;
}

std::string temp_dir(const std::string& tag) {
  namespace fs = std::filesystem;
  const auto p = fs::temp_directory_path() / ("swarmsight_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

}  // namespace swarmsight::testing
