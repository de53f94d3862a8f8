// The harnesses without libFuzzer (the project's default GCC build): every file named on
// the command line, or found in a folder named there, is run once (seeds and the
// regression inputs of earlier findings), then --seconds S of random one- to eight-byte
// changes of those inputs. A finding aborts, as under libFuzzer. With Clang,
// `scripts/test.sh --fuzz SECONDS` links the same harnesses with libFuzzer instead.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz.hpp"

int main(int argc, char** argv) {
    namespace fs = std::filesystem;
    double seconds = 0;
    std::vector<std::string> inputs;
    auto add = [&](const fs::path& p) {
        std::ifstream in(p, std::ios::binary);
        inputs.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    };
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--seconds" && i + 1 < argc) {
            seconds = std::stod(argv[++i]);
            continue;
        }
        std::error_code ec;
        if (fs::is_directory(a, ec)) {
            for (const auto& e : fs::recursive_directory_iterator(a, ec))
                if (e.is_regular_file() && e.file_size() <= (1u << 20)) add(e.path());
        } else if (fs::is_regular_file(a, ec)) {
            add(a);
        }
    }
    for (const std::string& s : inputs)
        LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
    std::size_t runs = inputs.size();
    if (inputs.empty()) inputs.push_back("");
    std::mt19937_64 rng(20261217);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
        std::string s = inputs[rng() % inputs.size()];
        const int changes = 1 + static_cast<int>(rng() % 8);
        for (int c = 0; c < changes; ++c) {
            const auto what = rng() % 4;
            if (s.empty() || what == 0)
                s.insert(s.begin() + static_cast<long>(s.empty() ? 0 : rng() % s.size()), static_cast<char>(rng()));
            else if (what == 1)
                s.erase(rng() % s.size(), 1 + rng() % 4);
            else
                s[rng() % s.size()] = static_cast<char>(what == 2 ? rng() : "0123456789 .-\n{}e"[rng() % 17]);
        }
        LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
        ++runs;
    }
    std::printf("%zu runs, no finding\n", runs);
    return 0;
}
