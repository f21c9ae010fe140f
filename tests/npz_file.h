// .npz files written by the tests themselves (test_capture_arrays, test_cli_fuzz): .npy images and
// a small zip writer, stored or deflated members, optionally with ZIP64 size fields as numpy's
// savez writes them (force_zip64). Both tests link zlib.
#pragma once
#include <zlib.h>
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace nlos::test {

using Bytes8 = std::vector<unsigned char>;

// A .npy image: the header dict numpy writes (padded so the data start on a 64-byte boundary,
// ending in a newline), then `data` as given. `version` 1 (2-byte header length) or 2 (4-byte).
inline Bytes8 npy_image(const std::string& descr, bool fortran, const std::vector<std::size_t>& shape,
                        const Bytes8& data, int version = 1) {
    std::string tuple = "(";
    for (std::size_t i = 0; i < shape.size(); ++i) tuple += (i ? ", " : "") + std::to_string(shape[i]);
    tuple += shape.size() == 1 ? ",)" : ")";
    std::string dict =
        "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': " + tuple + ", }";
    const std::size_t pre = version == 1 ? 10 : 12;
    while ((pre + dict.size() + 1) % 64) dict += ' ';
    dict += '\n';
    Bytes8 out = {0x93, 'N', 'U', 'M', 'P', 'Y', static_cast<unsigned char>(version), 0};
    const std::size_t len = dict.size();
    out.push_back(static_cast<unsigned char>(len & 0xff));
    out.push_back(static_cast<unsigned char>((len >> 8) & 0xff));
    if (version != 1) {
        out.push_back(static_cast<unsigned char>((len >> 16) & 0xff));
        out.push_back(static_cast<unsigned char>((len >> 24) & 0xff));
    }
    out.insert(out.end(), dict.begin(), dict.end());
    out.insert(out.end(), data.begin(), data.end());
    return out;
}

// The bytes of a vector of T (native = little-endian order).
template <class T>
Bytes8 raw_bytes(const std::vector<T>& v) {
    Bytes8 b(v.size() * sizeof(T));
    if (!b.empty()) std::memcpy(b.data(), v.data(), b.size());
    return b;
}

// A C-order float64 array as numpy saves it ('<f8').
inline Bytes8 npy_f8(const std::vector<std::size_t>& shape, const std::vector<double>& v) {
    return npy_image("<f8", false, shape, raw_bytes(v));
}

struct ZipMember {
    std::string name;
    Bytes8 data;
    bool deflate = false;
    bool zip64 = false;  // sizes as 0xffffffff with a ZIP64 extra field, in both headers (numpy's savez)
};

inline Bytes8 raw_deflate(const Bytes8& in) {
    z_stream s{};
    REQUIRE(deflateInit2(&s, 6, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY) == Z_OK);
    Bytes8 out(deflateBound(&s, static_cast<uLong>(in.size())) + 16);
    s.next_in = const_cast<unsigned char*>(in.data());
    s.avail_in = static_cast<uInt>(in.size());
    s.next_out = out.data();
    s.avail_out = static_cast<uInt>(out.size());
    REQUIRE(deflate(&s, Z_FINISH) == Z_STREAM_END);
    out.resize(s.total_out);
    deflateEnd(&s);
    return out;
}

// A zip archive of the members, in order.
inline Bytes8 zip_archive(const std::vector<ZipMember>& members) {
    Bytes8 out, cd;
    auto u16 = [](Bytes8& b, std::uint32_t v) {
        b.push_back(static_cast<unsigned char>(v & 0xff));
        b.push_back(static_cast<unsigned char>((v >> 8) & 0xff));
    };
    auto u32 = [&](Bytes8& b, std::uint32_t v) {
        u16(b, v & 0xffff);
        u16(b, v >> 16);
    };
    auto u64 = [&](Bytes8& b, std::uint64_t v) {
        u32(b, static_cast<std::uint32_t>(v));
        u32(b, static_cast<std::uint32_t>(v >> 32));
    };
    for (const ZipMember& m : members) {
        const Bytes8 body = m.deflate ? raw_deflate(m.data) : m.data;
        const std::uint32_t crc =
            static_cast<std::uint32_t>(crc32(0L, m.data.data(), static_cast<uInt>(m.data.size())));
        const std::uint32_t offset = static_cast<std::uint32_t>(out.size());
        Bytes8 extra;
        if (m.zip64) {
            u16(extra, 1);
            u16(extra, 16);
            u64(extra, m.data.size());
            u64(extra, body.size());
        }
        const std::uint32_t usize = m.zip64 ? 0xffffffffu : static_cast<std::uint32_t>(m.data.size());
        const std::uint32_t csize = m.zip64 ? 0xffffffffu : static_cast<std::uint32_t>(body.size());
        const std::uint16_t version = m.zip64 ? 45 : 20, method = m.deflate ? 8 : 0;
        // local header
        u32(out, 0x04034b50);
        u16(out, version);
        u16(out, 0);
        u16(out, method);
        u16(out, 0);
        u16(out, 0x21);
        u32(out, crc);
        u32(out, csize);
        u32(out, usize);
        u16(out, static_cast<std::uint32_t>(m.name.size()));
        u16(out, static_cast<std::uint32_t>(extra.size()));
        out.insert(out.end(), m.name.begin(), m.name.end());
        out.insert(out.end(), extra.begin(), extra.end());
        out.insert(out.end(), body.begin(), body.end());
        // central directory entry
        u32(cd, 0x02014b50);
        u16(cd, version);
        u16(cd, version);
        u16(cd, 0);
        u16(cd, method);
        u16(cd, 0);
        u16(cd, 0x21);
        u32(cd, crc);
        u32(cd, csize);
        u32(cd, usize);
        u16(cd, static_cast<std::uint32_t>(m.name.size()));
        u16(cd, static_cast<std::uint32_t>(extra.size()));
        u16(cd, 0);
        u16(cd, 0);
        u16(cd, 0);
        u32(cd, 0);
        u32(cd, offset);
        cd.insert(cd.end(), m.name.begin(), m.name.end());
        cd.insert(cd.end(), extra.begin(), extra.end());
    }
    const std::uint32_t cd_at = static_cast<std::uint32_t>(out.size());
    out.insert(out.end(), cd.begin(), cd.end());
    u32(out, 0x06054b50);
    u16(out, 0);
    u16(out, 0);
    u16(out, static_cast<std::uint32_t>(members.size()));
    u16(out, static_cast<std::uint32_t>(members.size()));
    u32(out, static_cast<std::uint32_t>(cd.size()));
    u32(out, cd_at);
    u16(out, 0);
    return out;
}

}  // namespace nlos::test
