#pragma once
// Work that may end the process, run in a child process instead: a third-party decoder whose
// assertions abort (GDCM as Debian builds it), or that may loop on a hostile file. The child
// is made by fork(), so it shares nothing with the caller after that; it sends its results
// back message by message (a frame on a pipe, the bytes in a shared memory file), and its
// standard error is captured so that the last thing it said can name what went wrong.
//
// fork() in a process with other threads copies only the calling thread: the work must not
// depend on a lock another thread may hold (it runs no TBB, no Python; it may allocate, and
// read files through iostreams). The child leaves with _exit(), so no exit handler of the
// caller (atexit, static destructors, a test framework's) runs twice.

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace smurf::detail {

/// The child's end: what `work` sends, the parent receives in the same order.
class ChildChannel {
 public:
  ChildChannel(int frames, int payloads) : frames_(frames), payloads_(payloads) {}
  void send(std::string_view message);
  /// A message of `size` bytes that `fill` writes in place (a decoder's output buffer, with
  /// no copy of it in the child).
  void send(std::size_t size, const std::function<void(char* to)>& fill);
  /// runInChild's own: the last frame, the work's end (`kind`) with its text.
  void finish(char kind, std::string_view text);

 private:
  int frames_, payloads_;
  std::uint64_t offset_ = 0;  // where the next message goes in the memory file
};

/// Runs `work` in a child process. Each message it sends is handed to `receive` in the caller's
/// process as it arrives. An exception `work` throws is thrown again here, as a smurf::Error of
/// the same kind (FileError, InvalidArgument, NumericalError, or Error for any other exception)
/// with the same what().
///
/// When the child ends before `work` returns (a signal, an exit), or sends nothing for `quiet`
/// (its standard error does not count),
/// it is killed if need be and `died` is called with how it ended, for example "was stopped by
/// signal 6 (Aborted): <the last line it wrote to its standard error>"; `died` must throw.
/// An exception from `receive` kills the child and propagates.
void runInChild(const std::function<void(ChildChannel&)>& work, const std::function<void(std::string_view)>& receive,
                const std::function<void(const std::string& how)>& died, std::chrono::milliseconds quiet);

}  // namespace smurf::detail
