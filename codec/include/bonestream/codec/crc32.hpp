// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320), as zlib and PNG compute it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace bonestream::codec {

uint32_t Crc32(const uint8_t* data, size_t size, uint32_t crc = 0);

}  // namespace bonestream::codec
