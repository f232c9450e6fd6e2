#include "swarmsight/runtime/executor.hpp"

#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>

namespace swarmsight::runtime {

Executor::Executor(std::string name, Clock& clock) : name_(std::move(name)), clock_(clock) {
  // Sim-time timers become due when /clock advances: wake up then.
  if (clock_.is_sim()) clock_.on_advance([this] { cv_.notify_all(); });
}

Executor::~Executor() { stop(); }

double Executor::timer_now() const {
  if (clock_.is_sim()) return clock_.now();
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

void Executor::post(std::function<void()> work) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stop_) return;
    work_.push_back(std::move(work));
  }
  cv_.notify_one();
}

uint64_t Executor::add_timer(double period_s, std::function<void()> cb) {
  if (!(period_s > 0.0) || !std::isfinite(period_s))
    throw std::invalid_argument("timer period must be > 0 s, got " + std::to_string(period_s));
  std::lock_guard<std::mutex> lock(mu_);
  const uint64_t id = next_timer_id_++;
  // A sim-time timer created before the first /clock is anchored when time starts.
  const double start = clock_.started() ? timer_now() : NAN;
  timers_[id] = Timer{period_s, start + period_s, std::move(cb)};
  cv_.notify_one();
  return id;
}

void Executor::cancel_timer(uint64_t id) {
  std::lock_guard<std::mutex> lock(mu_);
  timers_.erase(id);
}

void Executor::start() {
  std::lock_guard<std::mutex> lock(mu_);
  if (running_) return;
  running_ = true;
  stop_ = false;
  thread_ = std::thread([this] { loop(); });
}

void Executor::stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
    work_.clear();
  }
  cv_.notify_all();
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
  running_ = false;
}

void Executor::run_guarded(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    ++callback_errors_;
    if (on_error_) on_error_(e.what());
  } catch (...) {
    ++callback_errors_;
    if (on_error_) on_error_("unknown exception");
  }
}

void Executor::loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_) {
    if (!work_.empty()) {
      auto w = std::move(work_.front());
      work_.pop_front();
      lock.unlock();
      run_guarded(w);
      lock.lock();
      continue;
    }
    // Find the earliest due timer.
    const bool started = clock_.started();
    const double now = started ? timer_now() : 0.0;
    double earliest = INFINITY;
    uint64_t due_id = 0;
    for (auto& [id, t] : timers_) {
      if (!started) break;
      if (std::isnan(t.next)) t.next = now + t.period;
      if (t.next < earliest) {
        earliest = t.next;
        due_id = id;
      }
    }
    if (due_id && earliest <= now) {
      Timer& t = timers_[due_id];
      // Re-anchor when more than one period behind: fire once, no catch-up burst.
      t.next = (now - t.next > t.period) ? now + t.period : t.next + t.period;
      auto cb = t.cb;
      lock.unlock();
      run_guarded(cb);
      lock.lock();
      continue;
    }
    if (clock_.is_sim() || !std::isfinite(earliest)) {
      // Sim time advances by notification; the timeout only bounds shutdown latency.
      cv_.wait_for(lock, std::chrono::milliseconds(100));
    } else {
      const double wait_s = std::min(earliest - now, 1.0);
      cv_.wait_for(lock, std::chrono::duration<double>(wait_s));
    }
  }
}

}  // namespace swarmsight::runtime
