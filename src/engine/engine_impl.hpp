// Engine::Impl: what every Engine method runs through, shared by the files that implement them
// (engine.cpp: the point and quaternion operations; convert.cpp, trajectory.cpp, reduce.cpp: the
// rotation maths). A synchronous call runs its Dispatches on the calling thread; an async one
// validates on the calling thread, then queues its work for the Engine's workers.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "engine/backend.hpp"
#include "engine/future_state.hpp"
#include "engine/reject.hpp"
#include "gpu/runtime.hpp"
#include "vkrot/engine.hpp"

namespace vkrot {

struct Engine::Impl {
  Backend backend;
  std::string autoReason;  // why Backend::Auto chose `backend`; empty when it was requested
  std::unique_ptr<engine::ExecBackend> exec;
  std::atomic<std::uint64_t> calls{0}, bytesIn{0}, bytesOut{0};

  // The async queue and its workers (started on the first async call).
  struct Task {
    std::function<void()> work;
    std::shared_ptr<detail::FutureState> state;
  };
  std::mutex queueMutex;
  std::condition_variable queueChanged;
  std::deque<Task> queue;
  std::vector<std::thread> workers;
  bool stopping = false;

  ~Impl() {
    {
      std::lock_guard lock(queueMutex);
      stopping = true;
    }
    queueChanged.notify_all();
    for (auto& w : workers) w.join();
  }

  // Runs one validated Dispatch on the backend and counts it (one call per Engine operation:
  // an operation made of several Dispatches counts each).
  void run(const gpu::Dispatch& d) {
    ++calls;
    const std::uint32_t bindings = gpu::kernelSpec(d.kernel).bindings;
    for (std::uint32_t b = 0; b < bindings; ++b) {
      (b == iface::kBindingOut ? bytesOut : bytesIn) += d.count * d.arrays[b].elementBytes;
    }
    exec->run(d);
  }

  // The async form of a one-Dispatch operation: make() validates and builds the Dispatch on the
  // calling thread (its error goes to the future), a worker runs it.
  template <class Make>
  Future submit(Make&& make) {
    gpu::Dispatch d;
    try {
      d = make();
    } catch (...) {
      return failed(std::current_exception());  // rejected before it joins any batch
    }
    return submitWork([this, d] { run(d); });
  }

  // The async form of any operation: `work` (already validated by the caller) runs on a worker;
  // what it throws goes to the future. It may call run() any number of times and do host work
  // between (reductions, solves).
  Future submitWork(std::function<void()> work) {
    auto state = std::make_shared<detail::FutureState>();
    {
      std::lock_guard lock(queueMutex);
      queue.push_back({std::move(work), state});
      if (workers.size() < exec->asyncWorkers() && workers.size() < queue.size()) {
        workers.emplace_back([this] { workLoop(); });
      }
    }
    queueChanged.notify_one();
    return Future(state);
  }

  // A future that is already finished with `error` (an async call rejected while validating).
  static Future failed(std::exception_ptr error) {
    auto state = std::make_shared<detail::FutureState>();
    state->finish(std::move(error));
    return Future(state);
  }

  void workLoop() {
    std::unique_lock lock(queueMutex);
    for (;;) {
      queueChanged.wait(lock, [&] { return stopping || !queue.empty(); });
      if (queue.empty()) return;  // stopping, and every accepted call has run
      Task task = std::move(queue.front());
      queue.pop_front();
      lock.unlock();
      if (task.state->start()) {
        std::exception_ptr error;
        try {
          task.work();
        } catch (...) {
          error = std::current_exception();
        }
        task.state->finish(error);
      }
      lock.lock();
    }
  }
};

}  // namespace vkrot
