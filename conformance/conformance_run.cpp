// The conformance runner: decodes every stream of conformance/streams/MANIFEST.txt and
// compares it with its expected dump (interpolated frames within the tolerance of SPEC.md
// §6.9) and hashes and the features it must exercise, and checks
// that every stream of conformance/negative/MANIFEST.txt fails with its listed error.
//
//   conformance_run [CONFORMANCE_DIR] [-v]     (default ./conformance)
//
// Exit status 0 when everything conforms, 1 otherwise (each failure is listed on stderr).
#include <filesystem>
#include <iostream>

#include "bonestream/codec/file_io.hpp"
#include "conformance_common.hpp"

namespace bonestream::conformance {
namespace {

namespace fs = std::filesystem;

int Run(const fs::path& dir, bool verbose) {
  int failures = 0, passed = 0;
  auto fail = [&](const std::string& what) {
    std::cerr << "FAIL " << what << "\n";
    ++failures;
  };
  auto manifest_text = ReadFileText((dir / "streams" / "MANIFEST.txt").string());
  if (!manifest_text.ok()) {
    fail(manifest_text.error().ToString());
    return 1;
  }
  auto entries = ParseStreamManifest(*manifest_text, "streams/MANIFEST.txt");
  if (!entries.ok()) {
    fail(entries.error().ToString());
    return 1;
  }
  for (const StreamEntry& e : *entries) {
    const fs::path path = dir / "streams" / e.file;
    auto bytes = ReadFileBytes(path.string());
    if (!bytes.ok()) {
      fail(bytes.error().ToString());
      continue;
    }
    if (Sha256Hex(*bytes) != e.stream_sha) {
      fail(e.file + ": SHA-256 " + Sha256Hex(*bytes) + " differs from the manifest's " + e.stream_sha);
      continue;
    }
    auto decoded = DecodeConformance(*bytes, e.file);
    if (!decoded.ok()) {
      fail(e.file + ": " + decoded.error().ToString());
      continue;
    }
    const std::string stem = e.file.substr(0, e.file.rfind('.'));
    auto expected = ReadFileText((dir / "streams" / (stem + ".expected.txt")).string());
    if (!expected.ok()) {
      fail(expected.error().ToString());
      continue;
    }
    if (Sha256Hex(*expected) != e.expected_sha) {
      fail(stem + ".expected.txt: SHA-256 differs from the manifest");
      continue;
    }
    // key frames byte for byte, interpolated frames within the tolerance of SPEC.md §6.6.7
    // (those of a linear-interpolation stream byte for byte)
    const std::string mismatch = CompareDumps(decoded->dump, *expected, decoded->exact_interpolation);
    if (!mismatch.empty()) {
      fail(e.file + ": decoded output differs from " + stem + ".expected.txt: " + mismatch);
      continue;
    }
    if (decoded->features != e.features) {
      fail(e.file + ": features '" + decoded->features + "' differ from the manifest's '" + e.features + "'");
      continue;
    }
    ++passed;
    if (verbose) std::cout << "PASS " << e.file << "\n";
  }

  auto neg_text = ReadFileText((dir / "negative" / "MANIFEST.txt").string());
  if (!neg_text.ok()) {
    fail(neg_text.error().ToString());
    return 1;
  }
  auto negs = ParseNegativeManifest(*neg_text, "negative/MANIFEST.txt");
  if (!negs.ok()) {
    fail(negs.error().ToString());
    return 1;
  }
  for (const NegativeEntry& e : *negs) {
    auto bytes = ReadFileBytes((dir / "negative" / e.file).string());
    if (!bytes.ok()) {
      fail(bytes.error().ToString());
      continue;
    }
    const std::string problem = CheckNegative(*bytes, e);
    if (!problem.empty()) {
      fail(problem);
      continue;
    }
    ++passed;
    if (verbose) std::cout << "PASS " << e.file << " (" << e.code << ")\n";
  }
  std::cout << "conformance: " << passed << " passed, " << failures << " failed (" << entries->size() << " streams, "
            << negs->size() << " negative streams)\n";
  return failures == 0 ? 0 : 1;
}

}  // namespace
}  // namespace bonestream::conformance

int main(int argc, char** argv) {
  std::string dir = "conformance";
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-v" || a == "--verbose") {
      verbose = true;
    } else if (a == "-h" || a == "--help") {
      std::cout << "usage: conformance_run [CONFORMANCE_DIR] [-v]\n"
                   "Decodes conformance/streams/* against their expected dumps and hashes, and checks that\n"
                   "conformance/negative/* fail with their listed errors. Exit 0 when all conform.\n";
      return 0;
    } else {
      dir = a;
    }
  }
  return bonestream::conformance::Run(dir, verbose);
}
