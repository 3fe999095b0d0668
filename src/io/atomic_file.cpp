#include "screwdem/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "screwdem/core/error.hpp"

namespace screwdem::io {

namespace {
/// "<what> '<path>': no space left on device" (strerror with a lower-case first letter).
[[noreturn]] void fail(const std::string& what, const std::string& path) {
    std::string e = std::strerror(errno);
    if (!e.empty() && e[0] >= 'A' && e[0] <= 'Z' && !(e.size() > 1 && e[1] >= 'A' && e[1] <= 'Z'))
        e[0] = static_cast<char>(e[0] - 'A' + 'a');
    throw OutputError(what + " '" + path + "': " + e);
}

/// Writes all of `content` to `fd`, again after EINTR; false (errno set) on any other error.
bool write_all(int fd, std::string_view content) {
    std::size_t done = 0;
    while (done < content.size()) {
        const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            return false;
        }
        done += static_cast<std::size_t>(n);
    }
    return true;
}
}  // namespace

void write_file_atomically(const std::string& path, std::string_view content, bool durable) {
    write_file_atomically(path, std::span<const std::string_view>(&content, 1), durable);
}

void write_file_atomically(const std::string& path, std::span<const std::string_view> pieces, bool durable) {
    const std::string tmp = path + ".tmp." + std::to_string(::getpid());
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) fail("cannot create", path);
    for (const std::string_view content : pieces) {
        if (!write_all(fd, content)) {
            const int e = errno;
            ::close(fd);
            ::unlink(tmp.c_str());
            errno = e;
            fail("cannot write", path);
        }
    }
    // fsync so that a machine crash after the rename cannot leave an empty file under the new name;
    // a killed process alone would not need it (the page cache survives the process).
    if ((durable && ::fsync(fd) != 0) || ::close(fd) != 0) {
        const int e = errno;
        ::unlink(tmp.c_str());
        errno = e;
        fail("cannot write", path);
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        const int e = errno;
        ::unlink(tmp.c_str());
        errno = e;
        fail("cannot rename temporary file to", path);
    }
}

void overwrite_file_in_place(const std::string& path, std::string_view content) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) fail("cannot write", path);
    if (!write_all(fd, content)) {
        const int e = errno;
        ::close(fd);
        errno = e;
        fail("cannot write", path);
    }
    if (::fsync(fd) != 0 || ::close(fd) != 0) fail("cannot write", path);
}

std::string read_whole_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw InputError({path, 0, 0}, "", "cannot open file", "check the path and permissions");
    // Read straight into a string of the file's size (no stream buffer copy: a checkpoint of 10^6
    // particles is hundreds of MB).
    const std::streamoff size = in.tellg();
    std::string bytes;
    if (size > 0) {
        bytes.resize(static_cast<std::size_t>(size));
        in.seekg(0);
        in.read(bytes.data(), size);
        if (in.gcount() != size)
            throw InputError({path, 0, 0}, "", "read error (file shorter than its size)", "check the file system");
    } else {
        std::ostringstream ss;  // size unknown (a pipe or special file): read to the end
        in.clear();
        in.seekg(0);
        ss << in.rdbuf();
        bytes = ss.str();
    }
    if (in.bad()) throw InputError({path, 0, 0}, "", "read error", "check the file system");
    return bytes;
}

}  // namespace screwdem::io
