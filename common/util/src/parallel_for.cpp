#include "k10/util/parallel_for.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace k10 {
namespace {

std::atomic<int> configuredThreads{0};

// Set while a thread runs the body of a job: a nested parallelFor then runs serially, so a job
// never waits for workers that are busy with it.
thread_local bool insideJob = false;

// Workers that live for the whole process: starting threads on every call cost more than the
// work of small loops (e.g. one ball's support in the decimation), so they wait for jobs instead.
class WorkerPool {
  public:
    ~WorkerPool() {
        {
            std::lock_guard lock(mutex_);
            stopping_ = true;
        }
        wake_.notify_all();
        for (auto& w : workers_)
            w.join();
    }

    void run(size_t count, size_t grain, int workers,
             const std::function<void(size_t, size_t)>& body) {
        std::lock_guard submit(submitMutex_); // one job at a time
        const size_t chunks = (count + grain - 1) / grain;
        {
            std::unique_lock lock(mutex_);
            while (int(workers_.size()) < workers - 1) {
                const int index = int(workers_.size());
                workers_.emplace_back([this, index] { loop(index); });
            }
            body_ = &body;
            count_ = count;
            grain_ = grain;
            chunks_ = chunks;
            next_ = 0;
            failure_ = nullptr;
            helpers_ = workers - 1;
            pending_ = workers - 1;
            ++generation_;
        }
        wake_.notify_all();
        work();
        std::unique_lock lock(mutex_);
        finished_.wait(lock, [&] { return pending_ == 0; });
        body_ = nullptr;
        if (failure_)
            std::rethrow_exception(failure_);
    }

  private:
    void loop(int index) {
        uint64_t seen = 0;
        for (;;) {
            {
                std::unique_lock lock(mutex_);
                wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
                if (stopping_)
                    return;
                seen = generation_;
                if (index >= helpers_)
                    continue; // not needed for this job
            }
            work();
            {
                std::lock_guard lock(mutex_);
                --pending_;
            }
            finished_.notify_all();
        }
    }

    void work() {
        insideJob = true;
        try {
            for (;;) {
                const size_t c = next_.fetch_add(1);
                if (c >= chunks_)
                    break;
                const size_t begin = c * grain_;
                (*body_)(begin, std::min(count_, begin + grain_));
            }
        } catch (...) {
            std::lock_guard lock(mutex_);
            if (!failure_)
                failure_ = std::current_exception();
            next_ = chunks_;
        }
        insideJob = false;
    }

    std::mutex submitMutex_, mutex_;
    std::condition_variable wake_, finished_;
    std::vector<std::thread> workers_;
    const std::function<void(size_t, size_t)>* body_ = nullptr;
    size_t count_ = 0, grain_ = 1, chunks_ = 0;
    std::atomic<size_t> next_{0};
    std::exception_ptr failure_;
    int helpers_ = 0, pending_ = 0;
    uint64_t generation_ = 0;
    bool stopping_ = false;
};

WorkerPool& pool() {
    static WorkerPool instance;
    return instance;
}

} // namespace

int threadCount() {
    int n = configuredThreads.load();
    if (n > 0)
        return n;
    if (const char* env = std::getenv("K10_THREADS")) {
        int v = std::atoi(env);
        if (v > 0)
            return v;
    }
    return std::max(1u, std::thread::hardware_concurrency());
}

void setThreadCount(int n) {
    configuredThreads = n;
}

void parallelFor(size_t count, const std::function<void(size_t, size_t)>& body, size_t grain) {
    if (count == 0)
        return;
    grain = std::max<size_t>(1, grain);
    const size_t chunks = (count + grain - 1) / grain;
    const int workers = int(std::min<size_t>(size_t(threadCount()), chunks));
    if (workers <= 1 || insideJob) {
        body(0, count);
        return;
    }
    pool().run(count, grain, workers, body);
}

void parallelForChunks(size_t count, size_t grain,
                       const std::function<void(size_t, size_t, size_t)>& body) {
    if (count == 0)
        return;
    grain = std::max<size_t>(1, grain);
    const size_t chunks = (count + grain - 1) / grain;
    const int workers = int(std::min<size_t>(size_t(threadCount()), chunks));
    if (workers <= 1 || insideJob) {
        for (size_t c = 0; c < chunks; ++c)
            body(c, c * grain, std::min(count, (c + 1) * grain));
        return;
    }
    // The pool hands out exactly grain-aligned chunks.
    pool().run(count, grain, workers,
               [&](size_t begin, size_t end) { body(begin / grain, begin, end); });
}

} // namespace k10
