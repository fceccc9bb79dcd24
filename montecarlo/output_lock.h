// One process per output folder: a lock file in the folder a run writes
// (`bisac run`, `run --mpi` rank 0, `bisac merge`, bisac.run(out=): DIR/bisac-run.lock;
// `bisac run --shard I/N`: DIR/shard-I-of-N.lock, so the shards of one
// campaign share a folder). Two runs on one folder would replace each
// other's outputs and checkpoint and remove each other's temporary files.
//
// The file holds the holder's pid, host, start time and command; the holder
// keeps it open with an exclusive flock(2) and removes it when it ends.
//   - held by a live process (the flock is taken, or the pid is alive on
//     this host): refused, naming the pid and host;
//   - left by a process that is gone on this host (a SIGKILL, a crash: the
//     pid is dead): taken over, and the takeover is said (*note);
//   - written on another host: never taken over by itself (the pid cannot
//     be checked from here and a network file system may not carry the
//     flock); the message says how to remove it once that run is gone.
#ifndef BISAC_MONTECARLO_OUTPUT_LOCK_H_
#define BISAC_MONTECARLO_OUTPUT_LOCK_H_

#include <cstdint>
#include <string>

namespace bisac {

// DIR/bisac-run.lock, or with a shard DIR/shard-I-of-N.lock.
std::string OutputLockPath(const std::string& dir);
std::string ShardLockPath(const std::string& dir, std::uint64_t index, std::uint64_t count);

// This machine's host name (gethostname), "unknown" if it has none.
std::string HostName();

class OutputLock {
 public:
  OutputLock() = default;
  ~OutputLock();  // releases the lock (removes the file)
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

  // Takes the lock at `path` (creating its folder) for `command` (recorded
  // in the file). False with *why (one line: the holder's pid, host, start
  // and command, and what to do) when another run holds it or it cannot be
  // created. *note (may be null) is set to a line when a stale lock was taken over.
  bool Acquire(const std::string& path, const std::string& command, std::string* why,
               std::string* note);
  void Release();
  bool held() const { return fd_ >= 0; }
  // The last Acquire failed to create or write the file (not: in use).
  bool io_error() const { return io_error_; }

 private:
  std::string path_;
  std::string made_dir_;  // the folder Acquire created (removed on release if empty)
  int fd_ = -1;
  bool io_error_ = false;
};

// argv joined by spaces (recorded in the lock as the holder's command).
std::string CommandLine(int argc, char** argv);

// For the command line: takes `lock` at `path` for `bisac CMD` (command_line
// recorded); a refusal is printed as "bisac CMD: error: ..." and a takeover
// as "bisac CMD: ..." on stderr. Returns the exit status: 0 taken, 2 in use
// by another run, 1 the lock file cannot be written (a full disk).
int LockForCommand(const std::string& path, const std::string& cmd,
                   const std::string& command_line, OutputLock* lock);
int LockForCommand(const std::string& path, const std::string& cmd, int argc, char** argv,
                   OutputLock* lock);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_OUTPUT_LOCK_H_
