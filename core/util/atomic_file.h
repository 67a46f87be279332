#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace ltlens {

// Output files are replaced, never overwritten in place: the text goes to a temporary file in
// the same folder, is flushed to the disk (fsync) and renamed over the final name, so a full
// disk, a signal or a crash leaves either the old file or the whole new one, never a truncated
// one. Several files staged together replace their old versions only once all of them are
// written. InputError `FILE: cannot write (why)` on failure; the temporary files are removed.
class AtomicFiles {
public:
    AtomicFiles() = default;
    AtomicFiles(const AtomicFiles&) = delete;
    AtomicFiles& operator=(const AtomicFiles&) = delete;
    ~AtomicFiles(); // removes what was staged and not committed

    // Writes `text` to a temporary file next to `file`.
    void stage(const std::filesystem::path& file, std::string_view text);
    // A temporary name next to `file` for a writer that needs a path (a LibTorch save); call
    // stageWritten() once it is written.
    std::filesystem::path temporaryFor(const std::filesystem::path& file);
    void stageWritten(const std::filesystem::path& file);
    // Renames every staged file over its final name.
    void commit();

private:
    struct Staged {
        std::filesystem::path file;
        std::filesystem::path temporary;
        bool written = false;
    };
    std::vector<Staged> m_staged;
};

// One file, replaced atomically.
void writeFileAtomically(const std::filesystem::path& file, std::string_view text);

// Checked before a long computation, so that its result is not lost at the end. InputError
// naming `option` and the path unless the folder exists or can be created, and a file can be
// created in it. Creates the folder; leaves no file behind.
void requireWritableFolder(const std::filesystem::path& folder, const std::string& option);
// The same for an output file: its folder must be writable, and the file, when it exists, must
// be a regular file.
void requireWritableFile(const std::filesystem::path& file, const std::string& option);

} // namespace ltlens
