// MATLAB level-5 files: the structural check (check_mat_v5) and matio's conversion to doubles.
#include "core/mat_v5.h"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>

namespace nlos {

namespace {

// MATLAB level-5 files (the format of the LCT and f-k captures): a 128-byte header, then data
// elements, each a tag (type, byte count) and its bytes; miCOMPRESSED (15) elements are one zlib
// stream each. matio reads a truncated or damaged file without complaint (a cut compressed array
// comes back as zeros), so every element is checked to lie within the file and every compressed
// stream to inflate to its end with a valid checksum before matio reads anything.
// Other versions (7.3 = HDF5) are left to their reader.
// A MATLAB v5 32-bit word, in the file's byte order (`swap`: the other one).
std::uint32_t mat_u32(const unsigned char* b, bool swap) {
    std::uint32_t v =
        std::uint32_t(b[0]) | (std::uint32_t(b[1]) << 8) | (std::uint32_t(b[2]) << 16) | (std::uint32_t(b[3]) << 24);
    return swap ? __builtin_bswap32(v) : v;
}

// One numeric miMATRIX element (its 8-byte tag included, `avail` bytes of it at hand, `total` in
// the file): the real part must hold exactly the elements its dimensions claim. matio reads what
// the dimensions claim and does not check a short read, so a damaged dimension would load
// uninitialised memory as data.
void check_mat_matrix(const std::string& path, const std::string& where, const unsigned char* e, std::size_t avail,
                      std::uint64_t total, bool swap) {
    auto u32 = [swap](const unsigned char* b) { return mat_u32(b, swap); };
    const std::string bad = "damaged MATLAB file: the matrix " + where;
    std::size_t at = 8;  // past the miMATRIX tag
    // Reads a subelement's tag: (type, bytes, offset of its data, offset past it).
    auto sub = [&](std::uint32_t& type, std::uint64_t& bytes, std::size_t& data) {
        if (at + 8 > avail) throw InputError(path, bad + " ends inside its header");
        type = u32(e + at);
        if (type >> 16) {  // small element: size in the upper half, data in the tag's second word
            bytes = type >> 16;
            type &= 0xffff;
            data = at + 4;
            at += 8;
        } else {
            bytes = u32(e + at + 4);
            data = at + 8;
            at += 8 + static_cast<std::size_t>(std::min<std::uint64_t>((bytes + 7) & ~std::uint64_t(7), total));
        }
    };
    std::uint32_t type;
    std::uint64_t bytes;
    std::size_t data;
    sub(type, bytes, data);  // array flags
    if (type != 6 || bytes != 8 || data + 8 > avail) throw InputError(path, bad + " has damaged array flags");
    const unsigned cls = u32(e + data) & 0xff;
    if (cls < 6 || cls > 15) return;    // cell, struct, object, char, sparse: not a capture's data
    if (u32(e + data) & 0x800) return;  // complex: two parts (matio's own checks)
    sub(type, bytes, data);             // dimensions
    if (type != 5 || bytes < 8 || bytes % 4 || data + bytes > avail)
        throw InputError(path, bad + " has damaged dimensions");
    double count = 1;
    std::string dims;
    for (std::uint64_t k = 0; k < bytes; k += 4) {
        std::int32_t d = static_cast<std::int32_t>(u32(e + data + k));
        if (d < 0) throw InputError(path, bad + " has a negative dimension");
        count *= d;
        dims += (k ? "x" : "") + std::to_string(d);
    }
    sub(type, bytes, data);  // name
    if (type != 1) throw InputError(path, bad + " has a damaged name");
    sub(type, bytes, data);  // real part
    static const int kSize[] = {0, 1, 1, 2, 2, 4, 4, 4, 0, 8, 0, 0, 8, 8};
    if (type >= std::size(kSize) || kSize[type] == 0)
        throw InputError(path, bad + " has data of unknown type " + std::to_string(type));
    if (static_cast<double>(bytes) != count * kSize[type] || data + bytes > total)
        throw InputError(path, bad + " claims " + dims + " elements but holds " + std::to_string(bytes / kSize[type]));
}

}  // namespace

bool has_mat_magic(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    char buf[128] = {0};
    in.read(buf, sizeof buf);
    return std::strncmp(buf, "MATLAB", 6) == 0;
}

bool is_mat_v5(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char h[128];
    if (!in.read(reinterpret_cast<char*>(h), 128)) return false;
    if (h[126] == 'I' && h[127] == 'M') return (unsigned(h[125]) << 8 | h[124]) == 0x0100;
    if (h[126] == 'M' && h[127] == 'I') return (unsigned(h[124]) << 8 | h[125]) == 0x0100;
    return false;
}

void check_mat_v5(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    in.seekg(0, std::ios::end);
    const std::uint64_t n = static_cast<std::uint64_t>(in.tellg());
    in.seekg(0);
    unsigned char h[128];
    if (n < 128 || !in.read(reinterpret_cast<char*>(h), 128))
        throw InputError(path, "truncated MATLAB file: shorter than its 128-byte header");
    bool swap;
    if (h[126] == 'I' && h[127] == 'M')
        swap = false;
    else if (h[126] == 'M' && h[127] == 'I')
        swap = true;
    else
        throw InputError(path, "damaged MATLAB file: no endian indicator in its header");
    auto u32 = [swap](const unsigned char* b) { return mat_u32(b, swap); };
    unsigned version = swap ? (unsigned(h[124]) << 8 | h[125]) : (unsigned(h[125]) << 8 | h[124]);
    if (version != 0x0100) return;  // not level 5 (7.3 is HDF5 inside)
    std::uint64_t at = 128;
    std::vector<unsigned char> chunk(1 << 20), sink(1 << 18);
    while (at < n) {
        auto where = [&] { return "element at byte " + std::to_string(at); };
        unsigned char tag[8];
        if (n - at < 8 || !in.seekg(static_cast<std::streamoff>(at)) || !in.read(reinterpret_cast<char*>(tag), 8))
            throw InputError(path, "truncated MATLAB file: " + where() + " has no complete tag");
        std::uint32_t type = u32(tag), count = u32(tag + 4);
        if (type >> 16) {  // small data element: 1-4 bytes packed in the tag
            at += 8;
            continue;
        }
        if (count > n - at - 8)
            throw InputError(path, "truncated MATLAB file: " + where() + " declares " + std::to_string(count) +
                                       " bytes, " + std::to_string(n - at - 8) + " remain");
        if (type == 15) {
            z_stream z{};
            if (inflateInit(&z) != Z_OK) throw Error(path + ": zlib inflateInit failed");
            std::uint64_t left = count;
            int rc = Z_OK;
            std::vector<unsigned char> head;  // the first bytes of the inflated element
            while (rc == Z_OK) {
                if (z.avail_in == 0 && left > 0) {
                    std::size_t take = static_cast<std::size_t>(std::min<std::uint64_t>(left, chunk.size()));
                    if (!in.read(reinterpret_cast<char*>(chunk.data()), static_cast<std::streamsize>(take))) break;
                    left -= take;
                    z.next_in = chunk.data();
                    z.avail_in = static_cast<uInt>(take);
                }
                z.next_out = sink.data();
                z.avail_out = static_cast<uInt>(sink.size());
                rc = inflate(&z, Z_NO_FLUSH);
                if (head.size() < 4096)
                    head.insert(head.end(), sink.data(),
                                sink.data() + std::min<std::size_t>(4096 - head.size(), sink.size() - z.avail_out));
                if (rc == Z_BUF_ERROR && z.avail_in == 0 && left > 0) rc = Z_OK;  // needs the next chunk
            }
            const std::uint64_t inflated = z.total_out;
            inflateEnd(&z);
            if (rc != Z_STREAM_END)
                throw InputError(path, "damaged MATLAB file: the compressed " + where() +
                                           (rc == Z_BUF_ERROR || rc == Z_OK ? " ends before its zlib stream does"
                                                                            : " does not decompress (corrupt data)"));
            if (head.size() >= 8 && u32(head.data()) == 14)
                check_mat_matrix(path, where(), head.data(), head.size(), inflated, swap);
            at += 8 + static_cast<std::uint64_t>(count);
        } else {
            if (type == 14) {
                std::vector<unsigned char> e(static_cast<std::size_t>(std::min<std::uint64_t>(8 + count, 4096)));
                in.seekg(static_cast<std::streamoff>(at));
                if (!in.read(reinterpret_cast<char*>(e.data()), static_cast<std::streamsize>(e.size())))
                    throw InputError(path, "truncated MATLAB file: " + where() + " cannot be read");
                check_mat_matrix(path, where(), e.data(), e.size(), 8 + static_cast<std::uint64_t>(count), swap);
            }
            at += 8 + ((static_cast<std::uint64_t>(count) + 7) & ~std::uint64_t(7));
        }
    }
}

std::vector<double> mat_to_double(matvar_t* v, const std::string& where) {
    if (v->isComplex || v->class_type == MAT_C_CELL || v->class_type == MAT_C_STRUCT || v->class_type == MAT_C_CHAR)
        throw InputError(where, "expected a real numeric array");
    std::size_t n = 1;
    for (int i = 0; i < v->rank; ++i) n *= v->dims[i];
    std::vector<double> out(n);
    auto conv = [&](auto* p) {
        for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<double>(p[i]);
    };
    switch (v->data_type) {
        case MAT_T_DOUBLE: conv(static_cast<const double*>(v->data)); break;
        case MAT_T_SINGLE: conv(static_cast<const float*>(v->data)); break;
        case MAT_T_UINT16: conv(static_cast<const uint16_t*>(v->data)); break;
        case MAT_T_INT16: conv(static_cast<const int16_t*>(v->data)); break;
        case MAT_T_UINT32: conv(static_cast<const uint32_t*>(v->data)); break;
        case MAT_T_INT32: conv(static_cast<const int32_t*>(v->data)); break;
        case MAT_T_UINT8: conv(static_cast<const uint8_t*>(v->data)); break;
        case MAT_T_INT8: conv(static_cast<const int8_t*>(v->data)); break;
        case MAT_T_UINT64: conv(static_cast<const uint64_t*>(v->data)); break;
        case MAT_T_INT64: conv(static_cast<const int64_t*>(v->data)); break;
        default: throw InputError(where, "unsupported MATLAB data type");
    }
    return out;
}

}  // namespace nlos
