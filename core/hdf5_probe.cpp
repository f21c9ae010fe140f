#include "core/hdf5_probe.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

#include "core/error.h"

namespace nlos::detail {

namespace {
struct Plist {  // a property list, closed on scope exit
    hid_t id;
    explicit Plist(hid_t i) : id(i) {}
    ~Plist() {
        if (id >= 0) H5Pclose(id);
    }
    Plist(const Plist&) = delete;
    operator hid_t() const { return id; }
};
}  // namespace

// A variable-length string lives in a global heap collection ("GCOL"), which libhdf5 1.10 walks
// object by object when it reads one, trusting each object's stored size: a damaged size of 0
// makes that walk loop forever, a large one reads past the collection. Before reading a scalar
// variable-length string of contiguous layout (how this project and h5py write them), the same
// walk is made here on the file's bytes, and a collection it cannot walk (or one without the
// referenced object, or with an object shorter than the string) is refused. Other layouts and
// address sizes are left to the library.
void check_vlen_heap(hid_t d, hid_t file, const std::string& where) {
    haddr_t off = H5Dget_offset(d);
    const Plist fcpl(H5Fget_create_plist(file));
    std::size_t sa = 0, ss = 0;
    hsize_t userblock = 0;
    if (off == HADDR_UNDEF || fcpl < 0 || H5Pget_sizes(fcpl, &sa, &ss) < 0 || sa != 8 || ss != 8 ||
        H5Pget_userblock(fcpl, &userblock) < 0)
        return;
    ssize_t nl = H5Fget_name(file, nullptr, 0);
    if (nl <= 0) return;
    std::string path(static_cast<std::size_t>(nl) + 1, '\0');
    H5Fget_name(file, path.data(), path.size());
    path.resize(static_cast<std::size_t>(nl));
    std::ifstream in(path, std::ios::binary);
    if (!in) return;
    in.seekg(0, std::ios::end);
    const auto file_size = static_cast<std::uint64_t>(in.tellg());
    auto read_at = [&](std::uint64_t at, void* out, std::size_t n) {
        if (at > file_size || n > file_size - at)
            throw InputError(where, "points past the end of the file (a damaged file)");
        in.seekg(static_cast<std::streamoff>(at));
        in.read(static_cast<char*>(out), static_cast<std::streamsize>(n));
        if (!in) throw InputError(where, "cannot be read (a damaged file)");
    };
    // The stored element: sequence length (4), collection address (8), object index (4).
    unsigned char ref[16];
    read_at(userblock + off, ref, 16);
    std::uint32_t len = 0, index = 0;
    std::uint64_t addr = 0;
    std::memcpy(&len, ref, 4);
    std::memcpy(&addr, ref + 4, 8);
    std::memcpy(&index, ref + 12, 4);
    if (addr == 0 && len == 0) return;  // a null string: no heap object
    const std::string bad = "its string's heap collection is damaged";
    unsigned char head[16];
    read_at(userblock + addr, head, 16);
    std::uint64_t size = 0;
    std::memcpy(&size, head + 8, 8);
    if (std::memcmp(head, "GCOL", 4) != 0 || size < 16 || size > file_size - (userblock + addr))
        throw InputError(where, bad);
    std::vector<unsigned char> heap(static_cast<std::size_t>(size));
    read_at(userblock + addr, heap.data(), heap.size());
    bool found = false;
    for (std::uint64_t pos = 16; pos + 16 <= size;) {
        std::uint16_t idx = 0;
        std::uint64_t osize = 0;
        std::memcpy(&idx, &heap[pos], 2);
        std::memcpy(&osize, &heap[pos + 8], 8);
        // As libhdf5 advances: an object takes its header and its size rounded up to 8; the free
        // space object (index 0) takes its size, header included.
        std::uint64_t need = idx > 0 ? (osize > size ? size + 1 : 16 + ((osize + 7) & ~std::uint64_t(7))) : osize;
        if (need == 0 || need > size - pos) throw InputError(where, bad);
        if (idx > 0 && idx == index) found = osize >= len;
        pos += need;
    }
    if (!found) throw InputError(where, bad);
}

void hdf5_probe_walk(const char* path) {
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) return;
    auto visit = [](hid_t g, const char* name, const H5L_info_t*, void* file) -> herr_t {
        hid_t o = H5Oopen(g, name, H5P_DEFAULT);
        if (o < 0) return 0;
        H5O_info_t info;
        if (H5Oget_info2(o, &info, H5O_INFO_BASIC) >= 0 && info.type == H5O_TYPE_DATASET) {
            hid_t s = H5Dget_space(o), t = H5Dget_type(o), pl = H5Dget_create_plist(o);
            hssize_t n = s >= 0 ? H5Sget_simple_extent_npoints(s) : -1;
            std::size_t sz = t >= 0 ? H5Tget_size(t) : 0;
            (void)H5Dget_storage_size(o);
            bool vlen = t >= 0 && (H5Tget_class(t) == H5T_VLEN || H5Tis_variable_str(t) > 0);
            bool heap_ok = true;  // a collection the walk refuses is left to the parent's precise message
            if (vlen && n == 1) {
                try {
                    check_vlen_heap(o, *static_cast<hid_t*>(file), "");
                } catch (...) { heap_ok = false; }
            }
            if (heap_ok && vlen && t >= 0 && H5Tis_variable_str(t) > 0 && n > 0 && n <= 1024) {
                hid_t mt = H5Tcopy(H5T_C_S1);
                H5Tset_size(mt, H5T_VARIABLE);
                H5Tset_cset(mt, H5Tget_cset(t));  // as read_string reads it
                std::vector<char*> strs(static_cast<std::size_t>(n), nullptr);
                if (H5Dread(o, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, strs.data()) >= 0)
                    H5Dvlen_reclaim(mt, s, H5P_DEFAULT, strs.data());
                H5Tclose(mt);
            }
            if (!vlen && n > 0 && sz > 0 && static_cast<double>(n) * static_cast<double>(sz) <= 4.0 * (1 << 20)) {
                hid_t nt = H5Tget_native_type(t, H5T_DIR_ASCEND);
                if (nt >= 0) {
                    std::vector<unsigned char> buf(static_cast<std::size_t>(n) * H5Tget_size(nt));
                    (void)H5Dread(o, nt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
                    H5Tclose(nt);
                }
            }
            if (pl >= 0) H5Pclose(pl);
            if (t >= 0) H5Tclose(t);
            if (s >= 0) H5Sclose(s);
        }
        H5Oclose(o);
        return 0;
    };
    H5Lvisit(f, H5_INDEX_NAME, H5_ITER_INC, visit, &f);
    H5Fclose(f);
}

}  // namespace nlos::detail
