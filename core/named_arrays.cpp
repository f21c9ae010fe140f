#include "core/named_arrays.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>

#include "core/error.h"
#include "core/mat_v5.h"
#include "core/memory.h"

namespace nlos {

// ---- Element types and arrays -------------------------------------------------------------------

const char* to_string(DType t) {
    switch (t) {
        case DType::Bool: return "bool";
        case DType::Int8: return "int8";
        case DType::UInt8: return "uint8";
        case DType::Int16: return "int16";
        case DType::UInt16: return "uint16";
        case DType::Int32: return "int32";
        case DType::UInt32: return "uint32";
        case DType::Int64: return "int64";
        case DType::UInt64: return "uint64";
        case DType::Float32: return "float32";
        case DType::Float64: return "float64";
    }
    return "?";
}

std::size_t dtype_size(DType t) {
    switch (t) {
        case DType::Bool:
        case DType::Int8:
        case DType::UInt8: return 1;
        case DType::Int16:
        case DType::UInt16: return 2;
        case DType::Int32:
        case DType::UInt32:
        case DType::Float32: return 4;
        case DType::Int64:
        case DType::UInt64:
        case DType::Float64: return 8;
    }
    return 0;
}

namespace {

std::string shape_text(const std::vector<std::size_t>& shape) {
    if (shape.empty()) return "scalar";
    std::string s;
    for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? " x " : "") + std::to_string(shape[i]);
    return s;
}

// Product of the dimensions, or false when it (times `item` bytes) overflows 2^62.
bool element_count(const std::vector<std::size_t>& shape, std::size_t item, std::size_t& n) {
    const std::size_t limit = std::size_t(1) << 62;
    n = 1;
    for (std::size_t d : shape) {
        if (d != 0 && n > limit / d) return false;
        n *= d;
    }
    return item == 0 || n <= limit / item;
}

// Column-major (Fortran) order to C order, in place: the elements of `shape`, `item` bytes each.
void fortran_to_c(std::vector<unsigned char>& bytes, const std::vector<std::size_t>& shape, std::size_t item) {
    const std::size_t r = shape.size();
    if (r < 2) return;
    std::size_t n = 1;
    for (std::size_t d : shape) n *= d;
    if (n == 0) return;
    std::vector<unsigned char> out(bytes.size());
    std::vector<std::size_t> idx(r, 0), fstride(r, 1);
    for (std::size_t k = 1; k < r; ++k) fstride[k] = fstride[k - 1] * shape[k - 1];
    std::size_t src = 0;  // Fortran offset of idx, kept as idx advances in C order
    for (std::size_t lin = 0; lin < n; ++lin) {
        std::memcpy(out.data() + lin * item, bytes.data() + src * item, item);
        for (std::size_t k = r; k-- > 0;) {
            if (++idx[k] < shape[k]) {
                src += fstride[k];
                break;
            }
            src -= fstride[k] * (shape[k] - 1);
            idx[k] = 0;
        }
    }
    bytes.swap(out);
}

}  // namespace

std::size_t NumericArray::size() const {
    std::size_t n = 1;
    for (std::size_t d : shape) n *= d;
    return n;
}

double NumericArray::at(std::size_t i) const {
    double v = 0;
    visit_elements(*this, [&](auto* p) { v = static_cast<double>(p[i]); });
    return v;
}

std::vector<double> NumericArray::to_double() const {
    std::vector<double> out(size());
    visit_elements(*this, [&](auto* p) {
        for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<double>(p[i]);
    });
    return out;
}

std::string NumericArray::describe() const { return std::string(to_string(dtype)) + " " + shape_text(shape); }

NumericArray NumericArray::from_doubles(std::vector<std::size_t> shape, const std::vector<double>& values) {
    NumericArray a;
    a.dtype = DType::Float64;
    a.shape = std::move(shape);
    a.bytes.resize(values.size() * sizeof(double));
    if (!values.empty()) std::memcpy(a.bytes.data(), values.data(), a.bytes.size());
    return a;
}

NumericArray NumericArray::from_floats(std::vector<std::size_t> shape, const std::vector<float>& values) {
    NumericArray a;
    a.dtype = DType::Float32;
    a.shape = std::move(shape);
    a.bytes.resize(values.size() * sizeof(float));
    if (!values.empty()) std::memcpy(a.bytes.data(), values.data(), a.bytes.size());
    return a;
}

const NumericArray* NamedArrays::find(const std::string& name) const {
    for (const NamedArray& a : arrays)
        if (a.name == name) return &a.array;
    return nullptr;
}

std::string NamedArrays::listing() const {
    std::string s;
    for (const std::string& c : contents) s += (s.empty() ? "" : ", ") + c;
    return s.empty() ? "nothing" : s;
}

// ---- .npy ---------------------------------------------------------------------------------------

namespace {

// What a .npy header says.
struct NpyHeader {
    DType dtype = DType::Float64;
    bool swap = false;     // big-endian data (this machine is little-endian)
    bool fortran = false;  // column-major data
    std::vector<std::size_t> shape;
    std::size_t data_offset = 0;  // where the data start, past the header
};

// The header's Python dict literal: {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }.
// Parsed strictly, as numpy's own reader does: exactly these three keys.
class NpyDict {
public:
    NpyDict(const std::string& text, const std::string& where) : s_(text), where_(where) {}

    NpyHeader parse() {
        NpyHeader h;
        bool descr = false, fortran = false, shape = false;
        ws();
        expect('{');
        while (true) {
            ws();
            if (peek() == '}') break;
            std::string key = string_literal();
            ws();
            expect(':');
            ws();
            if (key == "descr") {
                if (peek() == '[') fail("structured arrays (a list descr) are not supported");
                parse_descr(string_literal(), h);
                descr = true;
            } else if (key == "fortran_order") {
                h.fortran = boolean();
                fortran = true;
            } else if (key == "shape") {
                h.shape = tuple();
                shape = true;
            } else {
                fail("unexpected key '" + key + "' (a .npy header holds descr, fortran_order and shape)");
            }
            ws();
            if (peek() == ',') ++i_;
        }
        expect('}');
        while (i_ < s_.size()) {
            if (s_[i_] != ' ' && s_[i_] != '\n' && s_[i_] != '\t' && s_[i_] != '\r' && s_[i_] != '\0')
                fail("text after the header's dictionary");
            ++i_;
        }
        if (!descr || !fortran || !shape) fail("the header lacks descr, fortran_order or shape");
        return h;
    }

private:
    [[noreturn]] void fail(const std::string& what) const { throw InputError(where_, "damaged .npy header: " + what); }
    char peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
    void ws() {
        while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
    }
    void expect(char c) {
        if (peek() != c) fail(std::string("expected '") + c + "'");
        ++i_;
    }
    std::string string_literal() {
        char q = peek();
        if (q != '\'' && q != '"') fail("expected a quoted string");
        std::size_t end = s_.find(q, i_ + 1);
        if (end == std::string::npos) fail("unterminated string");
        std::string v = s_.substr(i_ + 1, end - i_ - 1);
        i_ = end + 1;
        return v;
    }
    bool boolean() {
        if (s_.compare(i_, 4, "True") == 0) {
            i_ += 4;
            return true;
        }
        if (s_.compare(i_, 5, "False") == 0) {
            i_ += 5;
            return false;
        }
        fail("fortran_order must be True or False");
    }
    std::vector<std::size_t> tuple() {
        std::vector<std::size_t> d;
        expect('(');
        while (true) {
            ws();
            if (peek() == ')') break;
            if (peek() < '0' || peek() > '9') fail("shape must be a tuple of non-negative integers");
            std::size_t v = 0;
            while (peek() >= '0' && peek() <= '9') {
                if (v > (std::size_t(1) << 62) / 10) fail("a dimension of the shape is absurdly large");
                v = v * 10 + static_cast<std::size_t>(peek() - '0');
                ++i_;
            }
            if (peek() == 'L') ++i_;  // Python 2's long literal
            d.push_back(v);
            ws();
            if (peek() == ',') {
                ++i_;
                continue;
            }
            if (peek() != ')') fail("shape must be a tuple of non-negative integers");
        }
        expect(')');
        if (d.size() > 32) fail("more than 32 dimensions");
        return d;
    }
    void parse_descr(const std::string& d, NpyHeader& h) {
        if (d.size() < 2) fail("unknown dtype '" + d + "'");
        char order = d[0];
        std::string t = d.substr(1);
        if (order != '<' && order != '>' && order != '|' && order != '=') {
            order = '=';
            t = d;
        }
        static const struct {
            const char* code;
            DType type;
        } kTypes[] = {{"b1", DType::Bool},  {"?", DType::Bool},    {"i1", DType::Int8},    {"u1", DType::UInt8},
                      {"i2", DType::Int16}, {"u2", DType::UInt16}, {"i4", DType::Int32},   {"u4", DType::UInt32},
                      {"i8", DType::Int64}, {"u8", DType::UInt64}, {"f4", DType::Float32}, {"f8", DType::Float64}};
        for (const auto& k : kTypes)
            if (t == k.code) {
                h.dtype = k.type;
                h.swap = order == '>' && dtype_size(k.type) > 1;
                return;
            }
        if (!t.empty() && t[0] == 'c') fail("complex arrays ('" + d + "') are not supported: pass real arrays");
        if (t == "f2") fail("float16 arrays are not supported: convert to float32");
        fail("unsupported dtype '" + d + "' (real integers, booleans, float32 and float64 are read)");
    }

    const std::string& s_;
    std::string where_;
    std::size_t i_ = 0;
};

// The header of a .npy image of `size` bytes (of which `avail` are at hand).
NpyHeader parse_npy_header(const unsigned char* p, std::size_t avail, std::size_t size, const std::string& where) {
    static const unsigned char kMagic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
    if (avail < 10 || std::memcmp(p, kMagic, 6) != 0)
        throw InputError(where, "not a .npy array (no \\x93NUMPY signature)");
    const unsigned major = p[6];
    std::size_t len = 0, start = 0;
    if (major == 1) {
        len = p[8] | (std::size_t(p[9]) << 8);
        start = 10;
    } else if (major == 2 || major == 3) {
        if (avail < 12) throw InputError(where, "damaged .npy header: truncated");
        len = p[8] | (std::size_t(p[9]) << 8) | (std::size_t(p[10]) << 16) | (std::size_t(p[11]) << 24);
        start = 12;
    } else {
        throw InputError(where, "unsupported .npy format version " + std::to_string(major));
    }
    if (len > size - start) throw InputError(where, "damaged .npy header: it claims more bytes than the array holds");
    if (start + len > avail)
        throw InputError(where, "damaged .npy header: longer than " + std::to_string(avail) + " bytes");
    std::string text(reinterpret_cast<const char*>(p + start), len);
    NpyHeader h = NpyDict(text, where).parse();
    h.data_offset = start + len;
    return h;
}

// The array of a whole .npy image held in `buf` (consumed: the data are moved to the front).
NumericArray npy_from_buffer(std::vector<unsigned char>&& buf, const std::string& where) {
    NpyHeader h = parse_npy_header(buf.data(), buf.size(), buf.size(), where);
    const std::size_t item = dtype_size(h.dtype);
    std::size_t n = 0;
    if (!element_count(h.shape, item, n))
        throw InputError(where, "damaged .npy header: its shape " + shape_text(h.shape) + " is absurdly large");
    const std::size_t have = buf.size() - h.data_offset;
    if (have != n * item)
        throw InputError(where, "damaged .npy array: its shape " + shape_text(h.shape) + " of " + to_string(h.dtype) +
                                    " needs " + std::to_string(n * item) + " bytes of data, it holds " +
                                    std::to_string(have));
    NumericArray a;
    a.dtype = h.dtype;
    a.shape = h.shape;
    buf.erase(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(h.data_offset));
    a.bytes = std::move(buf);
    if (h.swap)
        for (std::size_t i = 0; i < n; ++i) std::reverse(a.bytes.begin() + i * item, a.bytes.begin() + (i + 1) * item);
    if (h.dtype == DType::Bool)
        for (auto& b : a.bytes)
            if (b > 1) throw InputError(where, "damaged .npy array: a boolean holds " + std::to_string(b));
    if (h.fortran) fortran_to_c(a.bytes, a.shape, item);
    return a;
}

}  // namespace

NumericArray parse_npy(const unsigned char* data, std::size_t size, const std::string& where) {
    return npy_from_buffer(std::vector<unsigned char>(data, data + size), where);
}

// ---- .npz (zip) ---------------------------------------------------------------------------------

namespace {

// Little-endian fields of zip records.
std::uint16_t le16(const unsigned char* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t le32(const unsigned char* p) {
    return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
}
std::uint64_t le64(const unsigned char* p) { return le32(p) | (std::uint64_t(le32(p + 4)) << 32); }

// The file, read at checked offsets.
class ZipFile {
public:
    explicit ZipFile(const std::string& path) : path_(path), in_(path, std::ios::binary) {
        if (!in_) throw InputError(path, "file does not exist or cannot be read");
        in_.seekg(0, std::ios::end);
        size_ = static_cast<std::uint64_t>(in_.tellg());
    }
    std::uint64_t size() const { return size_; }
    const std::string& path() const { return path_; }
    // n bytes at `at`; InputError ("truncated zip file: <what>") when they are not all in the file.
    std::vector<unsigned char> read(std::uint64_t at, std::uint64_t n, const std::string& what) {
        if (at > size_ || n > size_ - at)
            throw InputError(path_,
                             "damaged or truncated .npz (zip) file: " + what + " lies beyond the end of the file");
        std::vector<unsigned char> b(static_cast<std::size_t>(n));
        in_.clear();
        in_.seekg(static_cast<std::streamoff>(at));
        if (n && !in_.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(n)))
            throw InputError(path_, "cannot read " + what);
        return b;
    }

private:
    std::string path_;
    std::ifstream in_;
    std::uint64_t size_ = 0;
};

struct ZipEntry {
    std::string name;
    std::uint16_t flags = 0, method = 0;
    std::uint32_t crc = 0;
    std::uint64_t csize = 0, usize = 0, offset = 0;
};

// The central directory: every member's name, method, sizes and offset, checked against the file.
std::vector<ZipEntry> zip_directory(ZipFile& z) {
    const std::string bad = "damaged or truncated .npz (zip) file: ";
    const std::uint64_t n = z.size();
    if (n < 22) throw InputError(z.path(), bad + "shorter than a zip's end record (22 bytes)");
    // The end-of-central-directory record: the last "PK\5\6" whose comment ends the file.
    const std::uint64_t tail_len = std::min<std::uint64_t>(n, 22 + 65535);
    const std::uint64_t tail_at = n - tail_len;
    std::vector<unsigned char> tail = z.read(tail_at, tail_len, "the end record");
    std::int64_t eocd = -1;
    for (std::int64_t i = static_cast<std::int64_t>(tail_len) - 22; i >= 0; --i) {
        const unsigned char* p = tail.data() + i;
        if (le32(p) == 0x06054b50 && static_cast<std::uint64_t>(i) + 22 + le16(p + 20) == tail_len) {
            eocd = i;
            break;
        }
    }
    if (eocd < 0) throw InputError(z.path(), bad + "no end-of-central-directory record (truncated?)");
    const unsigned char* e = tail.data() + eocd;
    const std::uint64_t eocd_at = tail_at + static_cast<std::uint64_t>(eocd);
    std::uint64_t disk = le16(e + 4), cd_disk = le16(e + 6), entries = le16(e + 10), entries_here = le16(e + 8);
    std::uint64_t cd_size = le32(e + 12), cd_at = le32(e + 16);
    std::uint64_t cd_end_limit = eocd_at;  // the directory ends before the end records
    if (entries == 0xffff || entries_here == 0xffff || cd_size == 0xffffffffu || cd_at == 0xffffffffu) {
        // ZIP64: the locator just before the end record points at the ZIP64 end record.
        if (eocd_at < 20) throw InputError(z.path(), bad + "ZIP64 fields without a ZIP64 locator");
        std::vector<unsigned char> loc = z.read(eocd_at - 20, 20, "the ZIP64 locator");
        if (le32(loc.data()) != 0x07064b50) throw InputError(z.path(), bad + "ZIP64 fields without a ZIP64 locator");
        const std::uint64_t z64_at = le64(loc.data() + 8);
        if (z64_at > eocd_at - 20 || eocd_at - 20 - z64_at < 56)
            throw InputError(z.path(), bad + "the ZIP64 end record lies outside the file");
        std::vector<unsigned char> r = z.read(z64_at, 56, "the ZIP64 end record");
        if (le32(r.data()) != 0x06064b50) throw InputError(z.path(), bad + "the ZIP64 end record has no signature");
        disk = le32(r.data() + 16);
        cd_disk = le32(r.data() + 20);
        entries_here = le64(r.data() + 24);
        entries = le64(r.data() + 32);
        cd_size = le64(r.data() + 40);
        cd_at = le64(r.data() + 48);
        cd_end_limit = z64_at;
    }
    if (disk != 0 || cd_disk != 0 || entries_here != entries)
        throw InputError(z.path(), "multi-part (spanned) zip files are not supported");
    if (cd_at > cd_end_limit || cd_size > cd_end_limit - cd_at)
        throw InputError(z.path(), bad + "the central directory (" + std::to_string(cd_size) + " bytes at " +
                                       std::to_string(cd_at) + ") lies outside the file");
    if (entries > cd_size / 46)
        throw InputError(
            z.path(), bad + "the central directory cannot hold the " + std::to_string(entries) + " members it claims");
    std::vector<unsigned char> cd = z.read(cd_at, cd_size, "the central directory");
    std::vector<ZipEntry> out;
    std::size_t at = 0;
    for (std::uint64_t k = 0; k < entries; ++k) {
        const std::string which = "member " + std::to_string(k) + " of the central directory";
        if (cd.size() - at < 46 || le32(cd.data() + at) != 0x02014b50)
            throw InputError(z.path(), bad + which + " is damaged (no signature)");
        const unsigned char* h = cd.data() + at;
        ZipEntry ent;
        ent.flags = le16(h + 8);
        ent.method = le16(h + 10);
        ent.crc = le32(h + 16);
        ent.csize = le32(h + 20);
        ent.usize = le32(h + 24);
        const std::size_t name_len = le16(h + 28), extra_len = le16(h + 30), comment_len = le16(h + 32);
        const std::uint64_t disk_start = le16(h + 34);
        ent.offset = le32(h + 42);
        if (cd.size() - at - 46 < name_len + extra_len + comment_len)
            throw InputError(z.path(), bad + which + " runs past the directory's end");
        ent.name.assign(reinterpret_cast<const char*>(h + 46), name_len);
        // The ZIP64 extra field (0x0001) holds, in this order, the fields set to all ones above.
        const unsigned char* x = h + 46 + name_len;
        std::size_t xi = 0;
        while (xi + 4 <= extra_len) {
            const std::uint16_t id = le16(x + xi), len = le16(x + xi + 2);
            if (xi + 4 + len > extra_len) throw InputError(z.path(), bad + "a damaged extra field in " + ent.name);
            if (id == 0x0001) {
                std::size_t q = xi + 4;
                auto take = [&](std::uint64_t& field) {
                    if (q + 8 > xi + 4 + len) throw InputError(z.path(), bad + "a short ZIP64 field in " + ent.name);
                    field = le64(x + q);
                    q += 8;
                };
                if (ent.usize == 0xffffffffu) take(ent.usize);
                if (ent.csize == 0xffffffffu) take(ent.csize);
                if (ent.offset == 0xffffffffu) take(ent.offset);
            }
            xi += 4 + len;
        }
        if (disk_start != 0 && disk_start != 0xffff)
            throw InputError(z.path(), "multi-part (spanned) zip files are not supported");
        for (const ZipEntry& o : out)
            if (o.name == ent.name) throw InputError(z.path(), "the zip holds two members named " + ent.name);
        out.push_back(std::move(ent));
        at += 46 + name_len + extra_len + comment_len;
    }
    // Each member's data must lie before the directory.
    for (ZipEntry& ent : out) {
        const std::string where = z.path() + ": " + ent.name;
        if (ent.offset > cd_at || cd_at - ent.offset < 30)
            throw InputError(where, bad + "its local header lies outside the file's members");
        std::vector<unsigned char> lh = z.read(ent.offset, 30, "the local header of " + ent.name);
        if (le32(lh.data()) != 0x04034b50) throw InputError(where, bad + "its local header has no signature");
        const std::uint64_t data_at = ent.offset + 30 + le16(lh.data() + 26) + le16(lh.data() + 28);
        std::vector<unsigned char> lname = z.read(ent.offset + 30, le16(lh.data() + 26), "the name of " + ent.name);
        if (std::string(lname.begin(), lname.end()) != ent.name)
            throw InputError(where, bad + "its local header names another member");
        if (data_at > cd_at || ent.csize > cd_at - data_at)
            throw InputError(where, bad + "its " + std::to_string(ent.csize) + " bytes of data run past the members");
        ent.offset = data_at;  // from here on: where the data start
    }
    return out;
}

// The first `want` bytes (all when want >= usize) of a member's data, decompressed and, when whole,
// checked against the member's CRC-32. The buffer grows with the inflated data, never beyond
// `usize`: a member claiming a huge size does not allocate it unless its data inflate to it.
std::vector<unsigned char> zip_member(ZipFile& z, const ZipEntry& ent, std::uint64_t want) {
    const std::string where = z.path() + ": " + ent.name;
    const std::string bad = "damaged .npz (zip) member: ";
    if (ent.flags & 1) throw InputError(where, "encrypted zip members are not supported");
    const bool whole = want >= ent.usize;
    const std::uint64_t target = std::min(want, ent.usize);
    if (whole) check_fits_in_memory(static_cast<double>(ent.usize), where, "the array");
    std::vector<unsigned char> out;
    if (ent.method == 0) {  // stored
        if (ent.csize != ent.usize)
            throw InputError(where, bad + "stored with " + std::to_string(ent.csize) + " bytes but declares " +
                                        std::to_string(ent.usize));
        out = z.read(ent.offset, target, "the data of " + ent.name);
    } else if (ent.method == 8) {  // deflated (raw deflate, no zlib header)
        z_stream s{};
        if (inflateInit2(&s, -MAX_WBITS) != Z_OK) throw Error(where + ": zlib inflateInit failed");
        // A whole member gets room for one byte more than it declares, which catches data past it.
        const std::uint64_t cap = whole ? ent.usize + 1 : target;
        std::uint64_t in_at = ent.offset, in_left = ent.csize;
        std::vector<unsigned char> chunk;
        int rc = Z_OK;
        while (out.size() < cap) {
            if (s.avail_in == 0 && in_left > 0) {
                const std::uint64_t take = std::min<std::uint64_t>(in_left, 1 << 20);
                chunk = z.read(in_at, take, "the data of " + ent.name);
                in_at += take;
                in_left -= take;
                s.next_in = chunk.data();
                s.avail_in = static_cast<uInt>(take);
            }
            const std::size_t have = out.size();
            const std::size_t grow = static_cast<std::size_t>(std::min<std::uint64_t>(
                {cap - have, std::max<std::uint64_t>(have, std::uint64_t(1) << 16), std::uint64_t(1) << 30}));
            out.resize(have + grow);
            s.next_out = out.data() + have;
            s.avail_out = static_cast<uInt>(grow);
            rc = inflate(&s, Z_NO_FLUSH);
            out.resize(have + (grow - s.avail_out));
            if (rc == Z_STREAM_END) break;
            if (rc == Z_BUF_ERROR && s.avail_in == 0 && in_left == 0) break;  // the data end before the stream
            if (rc != Z_OK && rc != Z_BUF_ERROR) break;                       // corrupt data
        }
        inflateEnd(&s);
        if (whole) {
            if (out.size() > ent.usize)
                throw InputError(where,
                                 bad + "its data inflate past the " + std::to_string(ent.usize) + " bytes it declares");
            if (rc == Z_BUF_ERROR || rc == Z_OK)
                throw InputError(where, bad + "its compressed data end before its zlib stream does (truncated?)");
            if (rc != Z_STREAM_END) throw InputError(where, bad + "its data do not inflate (corrupt data)");
        }
    } else {
        throw InputError(where, "zip compression method " + std::to_string(ent.method) +
                                    " is not supported (stored and deflated members are read)");
    }
    if (whole) {
        if (out.size() != ent.usize)
            throw InputError(where, bad + "it inflates to " + std::to_string(out.size()) + " bytes, it declares " +
                                        std::to_string(ent.usize));
        const uLong crc = crc32_z(crc32(0L, Z_NULL, 0), out.data(), out.size());
        if (crc != ent.crc) throw InputError(where, bad + "its CRC-32 does not match its data");
    }
    return out;
}

}  // namespace

NamedArrays read_npz(const std::string& path, const std::vector<std::string>* only) {
    ZipFile z(path);
    NamedArrays out;
    out.path = path;
    for (const ZipEntry& ent : zip_directory(z)) {
        const std::string where = path + ": " + ent.name;
        const bool npy = ent.name.size() > 4 && ent.name.compare(ent.name.size() - 4, 4, ".npy") == 0;
        if (!npy) {
            out.contents.push_back(ent.name + " (not a .npy member)");
            continue;
        }
        const std::string name = ent.name.substr(0, ent.name.size() - 4);
        const bool wanted = !only || std::find(only->begin(), only->end(), name) != only->end();
        if (!wanted) {
            // Only the header, to say what the array is.
            std::vector<unsigned char> head = zip_member(z, ent, 4096);
            std::string what = ".npy";
            try {
                NpyHeader h = parse_npy_header(head.data(), head.size(), static_cast<std::size_t>(ent.usize), where);
                what = std::string(to_string(h.dtype)) + " " + shape_text(h.shape);
            } catch (const InputError&) {}
            out.contents.push_back(name + " (" + what + ")");
            continue;
        }
        NumericArray a = npy_from_buffer(zip_member(z, ent, ent.usize), where);
        out.contents.push_back(name + " (" + a.describe() + ")");
        out.arrays.push_back({name, std::move(a)});
    }
    return out;
}

// ---- MATLAB level 5 -----------------------------------------------------------------------------

namespace {

// What a matio variable is, for listings: "int32 16384 x 1024", "char 1 x 5", "complex double 2 x 2".
// `numeric` is set to the element type of a real numeric (or logical) array, and left alone otherwise.
std::string describe_mat(const matvar_t* v, bool& numeric, DType& type) {
    std::vector<std::size_t> dims(v->dims, v->dims + v->rank);
    static const struct {
        matio_classes cls;
        DType type;
    } kNumeric[] = {{MAT_C_DOUBLE, DType::Float64}, {MAT_C_SINGLE, DType::Float32}, {MAT_C_INT8, DType::Int8},
                    {MAT_C_UINT8, DType::UInt8},    {MAT_C_INT16, DType::Int16},    {MAT_C_UINT16, DType::UInt16},
                    {MAT_C_INT32, DType::Int32},    {MAT_C_UINT32, DType::UInt32},  {MAT_C_INT64, DType::Int64},
                    {MAT_C_UINT64, DType::UInt64}};
    for (const auto& k : kNumeric)
        if (v->class_type == k.cls) {
            DType t = v->isLogical ? DType::Bool : k.type;
            if (v->isComplex) return std::string("complex ") + to_string(t) + " " + shape_text(dims);
            numeric = true;
            type = t;
            return std::string(to_string(t)) + " " + shape_text(dims);
        }
    const char* kind = v->class_type == MAT_C_CHAR     ? "char"
                       : v->class_type == MAT_C_CELL   ? "cell"
                       : v->class_type == MAT_C_STRUCT ? "struct"
                       : v->class_type == MAT_C_SPARSE ? "sparse"
                                                       : "object";
    return std::string(kind) + " " + shape_text(dims);
}

}  // namespace

NamedArrays read_mat_arrays(const std::string& path, const std::vector<std::string>* only) {
    if (!has_mat_magic(path)) throw InputError(path, "not a MATLAB file (no MATLAB header)");
    if (!is_mat_v5(path))
        throw InputError(path,
                         "a MATLAB 7.3 (HDF5) file: named arrays are read from level-5 files only "
                         "(save with -v7 in MATLAB, or scipy.io.savemat)");
    check_mat_v5(path);
    MatFile mf(path);
    // First what the file holds, then the wanted variables by name.
    struct Var {
        std::string name, what;
        bool numeric = false;
        DType type = DType::Float64;
        std::vector<std::size_t> dims;
    };
    std::vector<Var> vars;
    while (true) {
        MatVar info(Mat_VarReadNextInfo(mf.m));
        if (!info.v) break;
        Var v;
        v.name = info.v->name ? info.v->name : "";
        v.what = describe_mat(info.v, v.numeric, v.type);
        v.dims.assign(info.v->dims, info.v->dims + info.v->rank);
        for (const Var& o : vars)
            if (o.name == v.name) throw InputError(path, "the file holds two variables named " + v.name);
        vars.push_back(std::move(v));
    }
    NamedArrays out;
    out.path = path;
    for (const Var& v : vars) {
        out.contents.push_back(v.name + " (" + v.what + ")");
        if (!v.numeric || v.name.empty()) continue;
        if (only && std::find(only->begin(), only->end(), v.name) == only->end()) continue;
        const std::string where = path + ": " + v.name;
        const std::size_t item = dtype_size(v.type);
        std::size_t n = 0;
        if (!element_count(v.dims, item, n)) throw InputError(where, "its dimensions are absurdly large");
        // matio's copy, and ours in C order
        check_fits_in_memory(2.0 * static_cast<double>(n) * item, where, "the array");
        MatVar data(Mat_VarRead(mf.m, v.name.c_str()));
        if (!data.v || (n > 0 && !data.v->data)) throw InputError(where, "cannot read the variable (damaged file?)");
        std::vector<std::size_t> dims(data.v->dims, data.v->dims + data.v->rank);
        if (dims != v.dims) throw InputError(where, "its dimensions changed while reading (damaged file?)");
        NumericArray a;
        a.shape = dims;
        switch (data.v->data_type) {
            case MAT_T_DOUBLE: a.dtype = DType::Float64; break;
            case MAT_T_SINGLE: a.dtype = DType::Float32; break;
            case MAT_T_INT8: a.dtype = DType::Int8; break;
            case MAT_T_UINT8: a.dtype = v.type == DType::Bool ? DType::Bool : DType::UInt8; break;
            case MAT_T_INT16: a.dtype = DType::Int16; break;
            case MAT_T_UINT16: a.dtype = DType::UInt16; break;
            case MAT_T_INT32: a.dtype = DType::Int32; break;
            case MAT_T_UINT32: a.dtype = DType::UInt32; break;
            case MAT_T_INT64: a.dtype = DType::Int64; break;
            case MAT_T_UINT64: a.dtype = DType::UInt64; break;
            default: throw InputError(where, "unsupported MATLAB data type");
        }
        const std::size_t sz = dtype_size(a.dtype);
        if (data.v->data_size != static_cast<int>(sz) ||
            static_cast<double>(data.v->nbytes) < static_cast<double>(n) * sz)
            throw InputError(where, "holds fewer values than its dimensions say (damaged file?)");
        a.bytes.assign(static_cast<const unsigned char*>(data.v->data),
                       static_cast<const unsigned char*>(data.v->data) + n * sz);
        if (a.dtype == DType::Bool)
            for (auto& b : a.bytes) b = b != 0;
        fortran_to_c(a.bytes, a.shape, sz);
        out.arrays.push_back({v.name, std::move(a)});
    }
    return out;
}

ArrayFileKind detect_array_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "file does not exist or cannot be read");
    unsigned char h[8] = {0};
    in.read(reinterpret_cast<char*>(h), sizeof h);
    if (h[0] == 'P' && h[1] == 'K' && ((h[2] == 3 && h[3] == 4) || (h[2] == 5 && h[3] == 6))) return ArrayFileKind::Npz;
    if (has_mat_magic(path)) return ArrayFileKind::Mat;
    static const unsigned char kHdf5[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    if (std::memcmp(h, kHdf5, 8) == 0)
        throw InputError(path, "an HDF5 file, not a file of named arrays (.npz or MATLAB level-5 .mat)");
    throw InputError(path, "not a file of named arrays: neither an .npz (zip) nor a MATLAB level-5 .mat file");
}

NamedArrays read_named_arrays(const std::string& path, const std::vector<std::string>* only) {
    return detect_array_file(path) == ArrayFileKind::Npz ? read_npz(path, only) : read_mat_arrays(path, only);
}

}  // namespace nlos
