// A bounded hand-over of values between threads (the point-cloud job's reader, engine and
// writer threads): push blocks while full, pop while empty; close() ends it after the queued
// values, abort() at once.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>

namespace vkrot::pointcloud {

template <class T>
class Channel {
 public:
  // At most `capacity` values wait in the channel.
  explicit Channel(std::size_t capacity) : capacity_(capacity) {}

  // False when the channel was aborted.
  bool push(T value) {
    std::unique_lock lock(mutex_);
    notFull_.wait(lock, [&] { return queue_.size() < capacity_ || aborted_; });
    if (aborted_) return false;
    queue_.push_back(std::move(value));
    notEmpty_.notify_one();
    return true;
  }
  // False at the end (closed and drained) or when aborted.
  bool pop(T& value) {
    std::unique_lock lock(mutex_);
    notEmpty_.wait(lock, [&] { return !queue_.empty() || closed_ || aborted_; });
    if (aborted_ || queue_.empty()) return false;
    value = std::move(queue_.front());
    queue_.pop_front();
    notFull_.notify_one();
    return true;
  }
  // No more values: pop() returns false once the queue is drained.
  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    notEmpty_.notify_all();
  }
  // Stops both sides now: push() and pop() return false.
  void abort() {
    std::lock_guard lock(mutex_);
    aborted_ = true;
    notEmpty_.notify_all();
    notFull_.notify_all();
  }

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable notEmpty_, notFull_;
  std::deque<T> queue_;
  bool closed_ = false;
  bool aborted_ = false;
};

}  // namespace vkrot::pointcloud
