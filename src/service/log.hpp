// The server's log: one line per event on stderr, as text or as one JSON object per line
// (--log-format json).
#pragma once

#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vkrot::service {

// A JSON value written verbatim (a number, an array, an object).
struct RawJson {
  std::string text;
};

// `text` as a JSON string literal, quotes included.
std::string jsonQuote(std::string_view text);

// One log line: an event name and fields in order.
class LogLine {
 public:
  explicit LogLine(std::string event) : event_(std::move(event)) {}
  LogLine& add(std::string key, std::string_view value);
  LogLine& add(std::string key, const char* value) { return add(std::move(key), std::string_view(value)); }
  LogLine& add(std::string key, long long value);
  LogLine& add(std::string key, RawJson value);
  const std::string& event() const { return event_; }
  // {"event":"...","key":value,...}
  std::string json() const;
  // "event key=value key=value"
  std::string text() const;

 private:
  std::string event_;
  std::vector<std::pair<std::string, RawJson>> jsonFields_;
  std::vector<std::pair<std::string, std::string>> textFields_;
};

// Writes lines to stderr, whole lines at a time (thread-safe).
class Logger {
 public:
  explicit Logger(bool json) : json_(json) {}
  void write(const LogLine& line);
  // A warning: event "warning" with a message.
  void warn(std::string_view message);

 private:
  bool json_;
  std::mutex mutex_;
};

}  // namespace vkrot::service
