#include "log.hpp"

#include <cstdio>

namespace vkrot::service {

std::string jsonQuote(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(c));
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

LogLine& LogLine::add(std::string key, std::string_view value) {
  jsonFields_.emplace_back(key, RawJson{jsonQuote(value)});
  textFields_.emplace_back(std::move(key), std::string(value));
  return *this;
}

LogLine& LogLine::add(std::string key, long long value) {
  jsonFields_.emplace_back(key, RawJson{std::to_string(value)});
  textFields_.emplace_back(std::move(key), std::to_string(value));
  return *this;
}

LogLine& LogLine::add(std::string key, RawJson value) {
  textFields_.emplace_back(key, value.text);
  jsonFields_.emplace_back(std::move(key), std::move(value));
  return *this;
}

std::string LogLine::json() const {
  std::string out = "{\"event\":" + jsonQuote(event_);
  for (const auto& [key, value] : jsonFields_) out += "," + jsonQuote(key) + ":" + value.text;
  return out + "}";
}

std::string LogLine::text() const {
  std::string out = "vkrot serve: " + event_;
  for (const auto& [key, value] : textFields_) out += " " + key + "=" + value;
  return out;
}

void Logger::write(const LogLine& line) {
  const std::string text = (json_ ? line.json() : line.text()) + "\n";
  std::lock_guard lock(mutex_);
  std::fwrite(text.data(), 1, text.size(), stderr);
  std::fflush(stderr);
}

void Logger::warn(std::string_view message) { write(LogLine("warning").add("message", message)); }

}  // namespace vkrot::service
