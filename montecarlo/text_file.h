// Reading a campaign or scenario file whole, with a size cap (issue 6): a path
// to /dev/zero, a FIFO that never ends, or a multi-gigabyte file by mistake is
// an error naming the file, not a hang that eats memory. Regular files, FIFOs
// and process substitutions (`<(...)`) up to the cap are read as usual.
#ifndef BISAC_MONTECARLO_TEXT_FILE_H_
#define BISAC_MONTECARLO_TEXT_FILE_H_

#include <cstddef>
#include <string>

namespace bisac {

// A campaign or scenario file is a few kB; 1 MiB leaves room for comments.
inline constexpr std::size_t kMaxConfigFileBytes = std::size_t{1} << 20;

// Reads `path` into *text. On failure returns false and sets *why to one line:
// "PATH: cannot open: REASON", "PATH: is a directory", or
// "PATH: longer than 1048576 bytes (a campaign or scenario file is a few kB)".
bool ReadConfigFile(const std::string& path, std::string* text, std::string* why,
                    std::size_t max_bytes = kMaxConfigFileBytes);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_TEXT_FILE_H_
