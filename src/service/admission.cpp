#include "admission.hpp"

namespace vkrot::service {

Admission::Ticket& Admission::Ticket::operator=(Ticket&& o) noexcept {
  if (this != &o) {
    release();
    owner_ = o.owner_;
    bytes_ = o.bytes_;
    o.owner_ = nullptr;
  }
  return *this;
}

void Admission::Ticket::release() {
  if (owner_) owner_->give(bytes_);
  owner_ = nullptr;
}

std::optional<Admission::Ticket> Admission::tryAdmit(std::uint64_t bytes) {
  std::uint64_t current = bytes_.load();
  do {
    if (bytes > maxBytes_ || current > maxBytes_ - bytes) return std::nullopt;
  } while (!bytes_.compare_exchange_weak(current, current + bytes));
  ++requests_;
  return Ticket(this, bytes);
}

void Admission::give(std::uint64_t bytes) {
  bytes_ -= bytes;
  --requests_;
}

WorkPool::WorkPool(unsigned threads) {
  if (threads == 0) threads = 1;
  for (unsigned i = 0; i < threads; ++i) threads_.emplace_back([this] { loop(); });
}

WorkPool::~WorkPool() { stop(); }

void WorkPool::submit(Task task) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(task));
  }
  wake_.notify_one();
}

std::size_t WorkPool::refuseQueued() {
  std::deque<Task> taken;
  {
    std::lock_guard lock(mutex_);
    taken.swap(queue_);
  }
  for (Task& t : taken) {
    if (t.refuse) t.refuse();
  }
  return taken.size();
}

std::size_t WorkPool::pending() const {
  std::lock_guard lock(mutex_);
  return queue_.size() + running_;
}

void WorkPool::stop() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
}

void WorkPool::loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping and nothing left
    Task task = std::move(queue_.front());
    queue_.pop_front();
    ++running_;
    lock.unlock();
    task.run();
    task = Task{};
    lock.lock();
    --running_;
  }
}

}  // namespace vkrot::service
