#include "io/durable_file.hpp"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace sinter {

void sync_to_disk(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  SINTER_VERIFY(fd >= 0, IoError, "cannot open " << path << " to sync it: " << std::strerror(errno));
  const int r = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  SINTER_VERIFY(r == 0 || directory, IoError, "cannot sync " << path << " to the disk (disk full?): " << std::strerror(err));
}

void require_free_space(const std::string& dir, double bytes, const std::string& what) {
  struct statvfs st {};
  if (::statvfs(dir.empty() ? "." : dir.c_str(), &st) != 0) return;
  const double free_bytes = double(st.f_bavail) * double(st.f_frsize);
  SINTER_VERIFY(free_bytes >= bytes, IoError,
                what << " needs " << bytes / 1e9 << " GB in " << (dir.empty() ? "." : dir) << ", only "
                     << free_bytes / 1e9 << " GB free (disk full?)");
}

void write_text_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  replace_atomically(path, tmp, [&] {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    SINTER_VERIFY(out.good(), IoError, "cannot write " << tmp);
    out << text;
    out.flush();
    SINTER_VERIFY(out.good(), IoError, "write failed (disk full?): " << tmp);
  });
}

}  // namespace sinter
