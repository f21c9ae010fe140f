// Typed errors. Library code throws; only apps/ turns them into "error: ..." and an exit code.
#pragma once
#include <stdexcept>
#include <string>

namespace nlos {

// An internal failure (a bug, an I/O failure the user could not prevent): exit code 1.
class Error : public std::runtime_error {
public:
    explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// Bad input from the user (file, config key, argument): exit code 2.
// `where` names the file and field ("capture.json: time.bins"), `what` says what is wrong.
class InputError : public Error {
public:
    InputError(const std::string& where, const std::string& what)
        : Error(where.empty() ? what : where + ": " + what), where_(where) {}
    const std::string& where() const { return where_; }

private:
    std::string where_;
};

}  // namespace nlos
