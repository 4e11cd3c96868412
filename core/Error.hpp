#pragma once
// The two kinds of failure a user meets. Each carries a one-line message that names the
// problem; the command-line front end maps them to exit codes.
#include <stdexcept>
#include <string>

namespace grains {

// Bad input: a scene key, a file, a flag. The front end exits with code 2.
class InputError : public std::runtime_error {
  public:
    explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

// A run that cannot go on: NaN, an unphysical overlap, a full disk. Exit code 3.
class RunError : public std::runtime_error {
  public:
    explicit RunError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace grains
