#include "annotator/frame_protocol.h"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace maskfarm {

namespace {

constexpr size_t kMaxHeader = 20;
constexpr size_t kMaxFrame = size_t{1} << 30;

}  // namespace

std::string Frame(const std::string& payload) {
  return std::to_string(payload.size()) + "\n" + payload;
}

bool TakeFrame(std::string& buffer, std::string& payload) {
  const size_t newline = buffer.find('\n');
  if (newline == std::string::npos) {
    if (buffer.size() > kMaxHeader) throw std::runtime_error("malformed frame header");
    return false;
  }
  const std::string header = buffer.substr(0, newline);
  if (header.empty() || header.size() > kMaxHeader ||
      header.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error("malformed frame header '" + header.substr(0, 40) + "'");
  }
  const size_t length = std::strtoull(header.c_str(), nullptr, 10);
  if (length > kMaxFrame) throw std::runtime_error("frame of " + header + " bytes is too large");
  if (buffer.size() - newline - 1 < length) return false;
  payload = buffer.substr(newline + 1, length);
  buffer.erase(0, newline + 1 + length);
  return true;
}

std::optional<std::string> ReadFrame(int fd) {
  static thread_local std::string buffer;
  std::string payload;
  char chunk[65536];
  while (!TakeFrame(buffer, payload)) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(std::string("cannot read a frame: ") + std::strerror(errno));
    if (n == 0) {
      if (!buffer.empty()) throw std::runtime_error("the stream ended inside a frame");
      return std::nullopt;
    }
    buffer.append(chunk, static_cast<size_t>(n));
  }
  return payload;
}

void WriteFrame(int fd, const std::string& payload) {
  const std::string frame = Frame(payload);
  size_t done = 0;
  while (done < frame.size()) {
    const ssize_t n = ::write(fd, frame.data() + done, frame.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error(std::string("cannot write a frame: ") + std::strerror(errno));
    done += static_cast<size_t>(n);
  }
}

}  // namespace maskfarm
