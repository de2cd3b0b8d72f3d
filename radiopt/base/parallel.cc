#include "radiopt/base/parallel.h"

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <vector>

namespace radiopt {
namespace internal {
namespace {

thread_local bool t_is_pool_thread = false;

class ThreadPool {
 public:
  ThreadPool() {
    const int size = HardwareThreads() - 1;
    for (int i = 0; i < size; ++i) threads_.emplace_back([this] { Work(); });
  }
  ~ThreadPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

  bool Run(int chunks, int helpers, const std::function<void(int)>& chunk) {
    if (t_is_pool_thread || threads_.empty()) return false;
    std::unique_lock<std::mutex> busy(run_mutex_, std::try_to_lock);
    if (!busy.owns_lock()) return false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = &chunk;
      chunks_ = chunks;
      next_.store(0);
      helpers_wanted_ = std::min(helpers, static_cast<int>(threads_.size()));
      joined_ = 0;
      closed_ = false;
      ++generation_;
    }
    wake_.notify_all();
    Claim(chunk);
    std::unique_lock<std::mutex> lock(mutex_);
    closed_ = true;  // No thread joins after this; wait for those that did.
    done_.wait(lock, [this] { return active_ == 0; });
    job_ = nullptr;
    return true;
  }

 private:
  void Claim(const std::function<void(int)>& chunk) {
    for (int c = next_.fetch_add(1); c < chunks_; c = next_.fetch_add(1)) chunk(c);
  }

  void Work() {
    t_is_pool_thread = true;
    uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
      if (closed_ || joined_ >= helpers_wanted_) continue;
      ++joined_;
      ++active_;
      const std::function<void(int)>* job = job_;
      lock.unlock();
      Claim(*job);
      lock.lock();
      if (--active_ == 0) done_.notify_all();
    }
  }

  std::vector<std::thread> threads_;
  std::mutex run_mutex_;  // One job at a time; others run inline.
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* job_ = nullptr;
  int chunks_ = 0;
  std::atomic<int> next_{0};
  int helpers_wanted_ = 0, joined_ = 0, active_ = 0;
  bool closed_ = false, stopping_ = false;
  uint64_t generation_ = 0;
};

}  // namespace

bool RunOnPool(int chunks, int helpers, const std::function<void(int)>& chunk) {
  static ThreadPool* pool = new ThreadPool();  // Lives until exit.
  return pool->Run(chunks, helpers, chunk);
}

}  // namespace internal
}  // namespace radiopt
