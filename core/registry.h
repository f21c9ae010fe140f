// A named table of entries: the one shape of the project's extension points, the reconstruction
// methods (recon/method.h), the `nlos` subcommands (apps/command.h), the scene kinds
// (scenes/scene_kinds.h) and the dataset families (dataset/families.h).
//
// An entry is a plain struct with at least
//     std::string name;         // what the user types; unique in its table
//     std::string description;  // one line, for --help and the listings
// and what it needs to do its work: its parameters (where they are its own) and the function that
// builds or runs it. Each table is written out in one place as a list of such entries, in the
// order its listings show (no self-registering statics, no registration hooks, no switch over an
// enum): adding a method, command, scene kind or family is adding one entry to one list.
//
// A template over the entry type rather than a common base class: the entries' functions differ
// in signature (a method runs on a Capture, a scene kind builds from its parameter strings, a
// command adds its CLI options), and a table of plain structs keeps each entry a brace-initialised
// literal. The template adds only what every table needs: lookup by name, the list of names, and
// the error for a name that is not in the table.
#pragma once
#include <string>
#include <vector>

#include "core/error.h"

namespace nlos {

template <class Entry>
class Registry {
public:
    // Keeps the entries in the given order. Two entries of one name are a programming error (Error).
    explicit Registry(std::vector<Entry> entries) : entries_(std::move(entries)) {
        for (std::size_t i = 0; i < entries_.size(); ++i)
            for (std::size_t j = 0; j < i; ++j)
                if (entries_[i].name == entries_[j].name)
                    throw Error("registry: two entries named '" + entries_[i].name + "'");
    }

    const std::vector<Entry>& entries() const { return entries_; }
    typename std::vector<Entry>::const_iterator begin() const { return entries_.begin(); }
    typename std::vector<Entry>::const_iterator end() const { return entries_.end(); }
    std::size_t size() const { return entries_.size(); }

    // The entry called `name`, or nullptr.
    const Entry* find(const std::string& name) const {
        for (const Entry& e : entries_)
            if (e.name == name) return &e;
        return nullptr;
    }
    // Every name in table order, comma-separated ("a, b, c"), for "unknown ... (known: ...)".
    std::string names() const {
        std::string s;
        for (const Entry& e : entries_) s += (s.empty() ? "" : ", ") + e.name;
        return s;
    }
    // The entry called `name`; otherwise InputError(where, "unknown <noun> '<name>' (known: <names()>)").
    const Entry& get(const std::string& name, const std::string& where, const std::string& noun) const {
        if (const Entry* e = find(name)) return *e;
        throw InputError(where, "unknown " + noun + " '" + name + "' (known: " + names() + ")");
    }

private:
    std::vector<Entry> entries_;
};

}  // namespace nlos
