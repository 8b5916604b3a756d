#pragma once
// The framing of the coordinator-worker channel: each message is its length in decimal, a
// newline, then that many bytes. It travels on dedicated file descriptors (tasks on the worker's
// fd 3, replies on its fd 4), so nothing a library prints on stdout can pass for a reply.

#include <optional>
#include <string>

namespace maskfarm {

inline constexpr int kTaskFd = 3;
inline constexpr int kReplyFd = 4;

std::string Frame(const std::string& payload);

// Takes the first whole frame off the front of `buffer` into `payload`; false while it is still
// incomplete. Throws std::runtime_error on a malformed header.
bool TakeFrame(std::string& buffer, std::string& payload);

// Blocking reads and writes on a descriptor, for the worker. ReadFrame returns nothing at the end
// of the stream; both throw std::runtime_error on I/O errors and malformed frames.
std::optional<std::string> ReadFrame(int fd);
void WriteFrame(int fd, const std::string& payload);

}  // namespace maskfarm
