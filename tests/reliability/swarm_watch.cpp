#include "swarm_watch.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "swarmsight/runtime/process_group.hpp"

namespace swarmsight::testing {

namespace fs = std::filesystem;
using swarmsight_msgs::msg::ComponentStatus;

std::optional<ProcSample> read_proc(pid_t pid) {
  // State is field 3, utime field 14, stime field 15 (proc(5)).
  const std::vector<std::string> f = proc_stat_fields("/proc/" + std::to_string(pid) + "/stat");
  if (f.size() < 13 || f[0] == "Z") return std::nullopt;  // a zombie has no memory to speak of
  ProcSample s;
  const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
  s.cpu_s = (std::stod(f[11]) + std::stod(f[12])) / tick;
  s.rss_mib = runtime::resident_mib(pid, "VmRSS:");
  return s;
}

std::map<std::string, pid_t> read_launch_pids(const std::string& out_dir) {
  std::map<std::string, pid_t> out;
  std::ifstream f(out_dir + "/pids.txt");
  for (std::string line; std::getline(f, line);) {
    if (line.empty() || line[0] == '#') continue;  // the header
    std::istringstream ss(line);
    std::string mode, name;
    long pid = 0;
    if (ss >> mode >> name >> pid) out[name] = static_cast<pid_t>(pid);  // the last mode's processes win
  }
  return out;
}

SlopeFit ls_slope(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = std::min(x.size(), y.size());
  if (n < 2) return {};
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < n; ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
  if (!(sxx > 0)) return {};
  SlopeFit f;
  f.slope = sxy / sxx;
  if (n >= 3) {
    double ssr = 0;  // residual sum of squares
    for (size_t i = 0; i < n; ++i) {
      const double r = y[i] - (my + f.slope * (x[i] - mx));
      ssr += r * r;
    }
    f.se = std::sqrt(ssr / static_cast<double>(n - 2) / sxx);
  }
  return f;
}

// ---------------------------------------------------------------------------

// Keeps only the newest status per (drone, component): a 30-minute soak
// hears ~10^5 statuses, which a Probe would all keep.
class StatusBoard::Reader : public eprosima::fastdds::dds::DataReaderListener {
 public:
  explicit Reader(TestParticipant& tp) : tp_(tp) {
    eprosima::fastdds::dds::TypeSupport type(new msgs::Traits<ComponentStatus>::PubSubType());
    auto* topic = tp.topics().get(runtime::dds_topic_name(topics::kStatus), type);
    reader_ = tp.subscriber()->create_datareader(topic, runtime::reader_qos(runtime::QosPreset::kStatus), this,
                                                 eprosima::fastdds::dds::StatusMask::data_available());
  }
  ~Reader() override {
    if (!reader_) return;
    reader_->set_listener(nullptr);
    tp_.subscriber()->delete_datareader(reader_);
  }
  void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
    ComponentStatus m;
    eprosima::fastdds::dds::SampleInfo si;
    while (r->take_next_sample(&m, &si) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      if (si.valid_data) {
        std::lock_guard<std::mutex> l(mu_);
        last_[{m.drone_id(), m.component_name()}] = m;
      }
  }
  std::vector<ComponentStatus> newest() const {
    std::lock_guard<std::mutex> l(mu_);
    std::vector<ComponentStatus> out;
    for (const auto& [k, s] : last_) out.push_back(s);
    return out;
  }

 private:
  TestParticipant& tp_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  mutable std::mutex mu_;
  std::map<std::pair<uint32_t, std::string>, ComponentStatus> last_;
};

StatusBoard::StatusBoard(TestParticipant& tp) : reader_(std::make_unique<Reader>(tp)) {}
StatusBoard::~StatusBoard() = default;

std::vector<ComponentStatus> StatusBoard::newest() const { return reader_->newest(); }

std::string StatusBoard::process_of(const ComponentStatus& s) {
  static const std::set<std::string> sim{"world_sim", "camera_sim"};
  if (s.component_name() == "container") return "";
  if (sim.count(s.component_name())) return "sim";
  return "drone_" + std::to_string(s.drone_id());
}

std::map<std::string, std::map<std::string, uint64_t>> StatusBoard::drops() const {
  std::map<std::string, std::map<std::string, uint64_t>> out;
  for (const auto& s : newest()) {
    const std::string p = process_of(s);
    if (p.empty()) continue;
    for (size_t i = 0; i < s.counter_names().size() && i < s.counter_values().size(); ++i)
      if (s.counter_names()[i].rfind("drop.", 0) == 0)
        out[p][s.component_name() + "/" + s.counter_names()[i]] = s.counter_values()[i];
  }
  return out;
}

std::optional<uint64_t> StatusBoard::counter(uint32_t id, const std::string& component, const std::string& name) const {
  for (const auto& s : newest()) {
    if (s.drone_id() != id || s.component_name() != component) continue;
    for (size_t i = 0; i < s.counter_names().size() && i < s.counter_values().size(); ++i)
      if (s.counter_names()[i] == name) return s.counter_values()[i];
  }
  return std::nullopt;
}

std::string StatusBoard::describe() const {
  std::string out;
  for (const auto& s : newest()) {
    out += "drone_" + std::to_string(s.drone_id()) + "/" + s.component_name() + ":";
    for (size_t i = 0; i < s.counter_names().size() && i < s.counter_values().size(); ++i)
      out += " " + s.counter_names()[i] + "=" + std::to_string(s.counter_values()[i]);
    out += " | " + s.summary() + "\n";
  }
  return out;
}

// ---------------------------------------------------------------------------

static double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

SwarmWatch::SwarmWatch(TestParticipant& tp, std::string out_dir)
    : out_dir_(std::move(out_dir)), board_(tp), t0_(wall_now()) {}

void SwarmWatch::sample() {
  const auto pids = read_launch_pids(out_dir_);
  if (!pids.empty()) pids_ = pids;
  const double t = wall_now() - t0_;
  const auto drops = board_.drops();
  std::map<std::string, uint64_t> totals;
  for (const auto& [p, reasons] : drops)
    for (const auto& [k, v] : reasons) totals[k] += v;
  drop_samples_.emplace_back(t, std::move(totals));
  for (const auto& [name, pid] : pids_) {
    const auto p = read_proc(pid);
    if (!p) continue;
    WatchRow r{t, name, p->rss_mib, p->cpu_s, 0};
    if (const auto it = drops.find(name); it != drops.end())
      for (const auto& [k, v] : it->second) r.drops += v;
    rows_.push_back(r);
  }
}

std::map<std::string, uint64_t> SwarmWatch::drops_between(double t0_s, double t1_s) const {
  std::map<std::string, uint64_t> out;
  const std::map<std::string, uint64_t>*first = nullptr, *last = nullptr;
  for (const auto& [t, m] : drop_samples_) {
    if (t >= t0_s && !first) first = &m;
    if (t <= t1_s) last = &m;
  }
  if (!first || !last) return out;
  for (const auto& [k, v] : *last) {
    const auto it = first->find(k);
    const uint64_t v0 = it == first->end() ? 0 : it->second;
    if (v > v0) out[k] = v - v0;
  }
  return out;
}

std::vector<WatchRow> SwarmWatch::of(const std::string& process) const {
  std::vector<WatchRow> out;
  for (const auto& r : rows_)
    if (r.process == process) out.push_back(r);
  return out;
}

std::vector<std::string> SwarmWatch::processes() const {
  std::set<std::string> s;
  for (const auto& r : rows_) s.insert(r.process);
  return {s.begin(), s.end()};
}

std::optional<SlopeFit> SwarmWatch::rss_slope_mib_per_10min(const std::string& process, double warmup_s) const {
  std::vector<double> x, y;
  for (const auto& r : of(process))
    if (r.t_s >= warmup_s) x.push_back(r.t_s), y.push_back(r.rss_mib);
  if (x.size() < 3) return std::nullopt;
  const SlopeFit f = ls_slope(x, y);
  return SlopeFit{f.slope * 600.0, f.se * 600.0};
}

std::vector<std::string> SwarmWatch::write(const std::string& dir, const std::string& name) const {
  std::vector<std::string> files;
  fs::create_directories(dir);
  const std::string csv = dir + "/" + name + ".csv";
  {
    std::ofstream f(csv);
    f << "t_s,process,rss_mib,cpu_s,drops\n";
    for (const auto& r : rows_)
      f << r.t_s << "," << r.process << "," << r.rss_mib << "," << r.cpu_s << "," << r.drops << "\n";
  }
  files.push_back(csv);
  // One column file per process for gnuplot (t, rss, cpu%, drops).
  const auto procs = processes();
  for (const auto& p : procs) {
    std::ofstream f(dir + "/" + name + "_" + p + ".dat");
    const auto rows = of(p);
    for (size_t i = 0; i < rows.size(); ++i) {
      const double cpu_pct =
          i == 0 ? 0.0 : 100.0 * (rows[i].cpu_s - rows[i - 1].cpu_s) / std::max(1e-9, rows[i].t_s - rows[i - 1].t_s);
      f << rows[i].t_s << " " << rows[i].rss_mib << " " << cpu_pct << " " << rows[i].drops << "\n";
    }
  }
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) return files;
  const std::string gp = dir + "/" + name + ".gp";
  {
    std::ofstream f(gp);
    const char* what[3][3] = {{"rss", "2", "resident memory [MiB]"},
                              {"cpu", "3", "CPU [% of one core, over the last period]"},
                              {"drops", "4", "drops counted on /swarm/status [1]"}};
    for (const auto& w : what) {
      f << "set terminal svg size 900,420 dynamic background rgb 'white'\n"
        << "set output '" << name << "_" << w[0] << ".svg'\n"
        << "set xlabel 'wall time [s]'\nset ylabel '" << w[2] << "'\nset key outside right\nset grid\n"
        << "plot ";
      for (size_t i = 0; i < procs.size(); ++i)
        f << (i ? ", " : "") << "'" << name << "_" << procs[i] << ".dat' using 1:" << w[1] << " with lines title '"
          << procs[i] << "'";
      f << "\n";
      files.push_back(dir + "/" + name + "_" + w[0] + ".svg");
    }
  }
  const std::string cmd = "cd '" + dir + "' && gnuplot '" + name + ".gp' > '" + name + "_gnuplot.log' 2>&1";
  if (std::system(cmd.c_str()) != 0) files.resize(1);
  return files;
}

}  // namespace swarmsight::testing
