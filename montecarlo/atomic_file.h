// Files that are either complete or absent: written to a temporary name beside
// the target, flushed, then renamed over it (rename is atomic on POSIX).
#ifndef BISAC_MONTECARLO_ATOMIC_FILE_H_
#define BISAC_MONTECARLO_ATOMIC_FILE_H_

#include <string>
#include <string_view>

namespace bisac {

// Writes `content` to `path` atomically. On failure (no space, no permission)
// removes the temporary file, leaves any earlier `path` untouched, returns
// false and sets *why to one line naming the file and the system error.
bool WriteFileAtomically(const std::string& path, std::string_view content,
                         std::string* why);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_ATOMIC_FILE_H_
