// The file versions of the .bba parse and serialization: the only file I/O of the BBA
// container, kept apart so that a decoder-only build leaves it out.
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/file_io.hpp"

namespace bonestream::codec {

Result<BbaFile> ReadBbaFile(const std::string& path) {
  BS_ASSIGN_OR_RETURN(auto bytes, ReadFileBytes(path));
  return ParseBbaFile(bytes.data(), bytes.size(), path);
}

Status WriteBbaFile(const std::string& path, const BbaFile& file) { return WriteFileAtomic(path, SerializeBbaFile(file)); }

}  // namespace bonestream::codec
