#include "screwdem/io/line_reader.hpp"

#include <zlib.h>

#include <cerrno>
#include <cstring>

#include "screwdem/core/error.hpp"

namespace screwdem::io {

namespace {
gzFile gz(void* f) { return static_cast<gzFile>(f); }
}  // namespace

LineReader::LineReader(const std::string& path) : path_(path) {
    errno = 0;
    gzFile f = gzopen(path.c_str(), "rb");
    if (!f)
        throw InputError({path, 0, 0}, "",
                         std::string("cannot open file: ") + (errno ? std::strerror(errno) : "out of memory"),
                         "check the path (relative paths are taken from the case file's folder)");
    // 128 KiB of input buffer (zlib's default is 8 KiB): fewer read calls on large packings.
    gzbuffer(f, 1u << 17);
    file_ = f;
}

LineReader::~LineReader() {
    if (file_) gzclose(gz(file_));
}

void LineReader::check_stream() const {
    int code = Z_OK;
    const char* message = gzerror(gz(file_), &code);
    if (code == Z_OK) return;
    if (code == Z_ERRNO)
        throw InputError({path_, line_ + 1, 0}, "", std::string("read error: ") + std::strerror(errno),
                         "check the file system");
    // Z_BUF_ERROR: the gzip stream ended early (truncated); Z_DATA_ERROR: corrupt data or checksum.
    throw InputError({path_, line_ + 1, 0}, "",
                     std::string("gzip stream is damaged or truncated (zlib: ") + message + ")",
                     "re-create or re-download the file");
}

bool LineReader::next(std::string& line) {
    if (!file_) return false;
    line.clear();
    char buffer[8192];
    bool any = false;
    while (gzgets(gz(file_), buffer, sizeof buffer)) {
        any = true;
        line.append(buffer);
        if (!line.empty() && line.back() == '\n') break;
    }
    check_stream();  // a damaged stream is an error, not a short file
    if (!any) return false;
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    ++line_;
    return true;
}

}  // namespace screwdem::io
