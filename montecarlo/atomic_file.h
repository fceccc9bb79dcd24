// Files that are either complete or absent: written to a temporary name beside
// the target, flushed (fsync), then renamed over it (rename is atomic on
// POSIX), and the folder synced so that the rename itself survives a power
// loss (issue 15).
#ifndef BISAC_MONTECARLO_ATOMIC_FILE_H_
#define BISAC_MONTECARLO_ATOMIC_FILE_H_

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bisac {

// Writes `content` to `path` atomically. On failure (no space, no permission)
// removes the temporary file, leaves any earlier `path` untouched, returns
// false and sets *why to one line naming the file and the system error.
bool WriteFileAtomically(const std::string& path, std::string_view content,
                         std::string* why);

// fsyncs the folder holding `path` (after a rename into it). False with *why
// naming the folder and the system error.
bool SyncParentDirectory(const std::string& path, std::string* why);

// Removes the temporary files PATH.tmp.* that a writer killed before its
// rename left beside `path` (SIGKILL cannot be caught); a temporary file of
// a process that still runs on this host is kept.
void RemoveStaleTemporaries(const std::string& path);

// A set of files, all or nothing (issue 6): every file is first written and
// flushed under a temporary name; only when all of them are on disk are they
// renamed over their targets, in order (put the file that marks a complete
// set last). A failure while writing (a full disk, a file size limit) removes
// every temporary file and leaves all earlier targets untouched.
bool WriteFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files,
                          std::string* why);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_ATOMIC_FILE_H_
