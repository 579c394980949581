// acl_compare: ACL (the Animation Compression Library, github.com/nfrechette/acl) and
// bonestream side by side on one clip, measured by bonestream's own forward kinematics
// (issue 15, item 4). Built only when CMake is given -DBONESTREAM_ACL_DIR (and
// -DBONESTREAM_RTM_DIR): ACL's public headers, checked out outside the project tree. See
// bench/acl_compare/README.md.
//
//   acl_compare CLIP [--gltf-fps F] [--precision P | --max-error E|E%] [--shell-distance D]
//               [--bba FILE.bba] [--rounds N] [--cold-samples K] [--json OUT]
//
// 1. The clip (BVH or glTF) is read by the project's loader (tools/lib LoadSkeletalClip).
// 2. Every bone that is not a BVH End Site becomes one ACL qvvf track; its local transform
//    per frame is scene::AnimatedFields (rest registration + the BVH channels, rotation order
//    included) turned into translation, rotation, scale (ComposeTransform's matrix column 3 for
//    the translation, so a VRML center folds in; a scale orientation with non-uniform scale is
//    refused: qvv cannot represent it).
// 3. ACL compresses with get_default_compression_settings() and its qvvf_transform_error_metric;
//    the per-track precision and shell distance are ACL's defaults (0.01 and 3.0, "cm" in ACL's
//    documentation, applied here in model units) unless --precision / --shell-distance are given.
//    --max-error E: ACL's precision searched (bisection over log2 precision, 16 compressions)
//    for the smallest ACL clip whose measured max error (below) is at most E (E% = of the height).
// 4. ACL decompresses every frame (seek at frame / rate, sample_rounding_policy::none, as a game
//    samples it; default_transform_decompression_settings); world joint positions are computed
//    by the project's ComposeTransform and parent chain (scene::WorldTransforms does the same for
//    the source pose), End Sites from their parent's decoded world transform and their rest
//    offset. Error = the metric of conformance/SPEC.md §7.2: Euclidean distance per joint,
//    every joint (End Sites included), max over frames, model units; also reported without
//    End Sites.
// 5. Sizes: ACL's compressed_tracks::get_size() (the whole compressed clip, header included),
//    kbit/s = bytes * 8 / (frames / fps) / 1000, the same duration bap_encode uses.
// 6. Decode speed, one core, CPU time of this thread: "warm" = every frame of the clip in order,
//    repeated `rounds` times, ACL and bonestream (--bba) alternating round by round so that both
//    see the same machine load; median and best round. "cold" (ACL only) = one pose at a time
//    after evicting ACL's compressed clip and decompression context from the caches (clflush),
//    wall time per pose, median over K poses. bone-samples/s = poses/s x the animated bones of
//    the skeleton (the count bench/bba_codec_bench uses), for both codecs.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define ACL_COMPARE_CLFLUSH 1
#endif

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wclass-memaccess"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <acl/compression/compress.h>
#include <acl/compression/track_array.h>
#include <acl/compression/transform_error_metrics.h>
#include <acl/core/ansi_allocator.h>
#include <acl/decompression/decompress.h>
#include <acl/version.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include <nlohmann/json.hpp>

#include "bba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/scene/skeleton.hpp"
#include "bonestream/scene/transform.hpp"

using namespace bonestream;

namespace {

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// A local transform as ACL stores it.
struct Qvv {
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
  glm::dvec3 translation{0.0};
  glm::dvec3 scale{1.0};
};

bool IsIdentity(const glm::dquat& q) { return std::abs(std::abs(q.w) - 1.0) < 1e-12; }

// The local transform of bone b in `values` as translation/rotation/scale, or false when the
// VRML fields cannot be written that way (scale orientation with non-uniform scale).
bool LocalQvv(const scene::Bone& b, const codec::BoneValues& values, Qvv* out) {
  const scene::TransformFields f = scene::AnimatedFields(b, values);
  const bool uniform = std::abs(f.scale.x - f.scale.y) < 1e-12 && std::abs(f.scale.x - f.scale.z) < 1e-12;
  if (!IsIdentity(f.scale_orientation) && !uniform) return false;
  const glm::dmat4 m = scene::ComposeTransform(f);
  out->rotation = glm::normalize(f.rotation);
  out->translation = glm::dvec3(m[3]);  // T + C - R S C: the center folded in
  out->scale = f.scale;
  return true;
}

scene::TransformFields FieldsOf(const Qvv& q) {
  scene::TransformFields f;
  f.translation = q.translation;
  f.rotation = q.rotation;
  f.scale = q.scale;
  return f;
}

// World joint positions from local transforms (one per bone; End Sites use their rest), by the
// project's composition: world = parent world * ComposeTransform(local).
void JointPositionsOfLocals(const scene::Skeleton& s, const std::vector<Qvv>& local, std::vector<glm::dvec3>* out) {
  std::vector<glm::dmat4> world(s.bones.size());
  out->resize(s.bones.size());
  for (size_t i = 0; i < s.bones.size(); ++i) {
    const glm::dmat4 m = scene::ComposeTransform(FieldsOf(local[i]));
    const int p = s.bones[i].parent;
    world[i] = p >= 0 && p < static_cast<int>(i) ? world[static_cast<size_t>(p)] * m : m;
    (*out)[i] = glm::dvec3(world[i][3]);
  }
}

struct ErrorAcc {
  double max_all = 0.0, max_bones = 0.0, sum = 0.0;
  size_t count = 0, worst_frame = 0, worst_joint = 0;
  void Add(const scene::Skeleton& s, size_t frame, const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
    for (size_t j = 0; j < a.size(); ++j) {
      const double d = glm::distance(a[j], b[j]);
      if (d > max_all) {
        max_all = d;
        worst_frame = frame;
        worst_joint = j;
      }
      if (!s.bones[j].end_site) max_bones = std::max(max_bones, d);
      sum += d;
      ++count;
    }
  }
  nlohmann::json Json(const scene::Skeleton& s, double height) const {
    return {{"max_err", max_all},
            {"max_err_no_end_sites", max_bones},
            {"mean_err", count ? sum / static_cast<double>(count) : 0.0},
            {"err_pct_height", height > 0 ? 100.0 * max_all / height : 0.0},
            {"worst_frame", worst_frame},
            {"worst_joint", s.bones.empty() ? std::string() : s.bones[worst_joint].name}};
  }
};

// ACL output: the decoded local transforms of every track.
struct PoseWriter : public acl::track_writer {
  explicit PoseWriter(std::vector<rtm::qvvf>* p) : pose(p) {}
  void RTM_SIMD_CALL write_rotation(uint32_t i, rtm::quatf_arg0 r) { (*pose)[i].rotation = r; }
  void RTM_SIMD_CALL write_translation(uint32_t i, rtm::vector4f_arg0 t) { (*pose)[i].translation = t; }
  void RTM_SIMD_CALL write_scale(uint32_t i, rtm::vector4f_arg0 s) { (*pose)[i].scale = s; }
  std::vector<rtm::qvvf>* pose;
};

Qvv QvvOf(const rtm::qvvf& t) {
  Qvv q;
  q.rotation = glm::dquat(rtm::quat_get_w(t.rotation), rtm::quat_get_x(t.rotation), rtm::quat_get_y(t.rotation), rtm::quat_get_z(t.rotation));
  q.translation = glm::dvec3(rtm::vector_get_x(t.translation), rtm::vector_get_y(t.translation), rtm::vector_get_z(t.translation));
  q.scale = glm::dvec3(rtm::vector_get_x(t.scale), rtm::vector_get_y(t.scale), rtm::vector_get_z(t.scale));
  return q;
}

rtm::qvvf QvvfOf(const Qvv& q) {
  return rtm::qvv_set(rtm::quat_set(static_cast<float>(q.rotation.x), static_cast<float>(q.rotation.y), static_cast<float>(q.rotation.z), static_cast<float>(q.rotation.w)),
                      rtm::vector_set(static_cast<float>(q.translation.x), static_cast<float>(q.translation.y), static_cast<float>(q.translation.z)),
                      rtm::vector_set(static_cast<float>(q.scale.x), static_cast<float>(q.scale.y), static_cast<float>(q.scale.z)));
}

void Flush(const void* p, size_t n) {
#ifdef ACL_COMPARE_CLFLUSH
  const char* c = static_cast<const char*>(p);
  for (size_t i = 0; i < n; i += 64) _mm_clflush(c + i);
  _mm_mfence();
#else
  (void)p;
  (void)n;
#endif
}

int Usage() {
  std::fprintf(stderr,
               "usage: acl_compare CLIP(.bvh|.glb|.gltf) [--gltf-fps F] [--precision P] [--shell-distance D]\n"
               "                   [--max-error E|E%%] [--bba FILE.bba] [--rounds N] [--cold-samples K] [--json OUT]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string clip_path, bba_path, json_path;
  double gltf_fps = 30.0;
  double precision = -1.0, shell = -1.0, target_error = -1.0;
  std::string target_text;
  int rounds = 15, cold_samples = 400;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "acl_compare: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--gltf-fps") gltf_fps = std::atof(next());
    else if (a == "--precision") precision = std::atof(next());
    else if (a == "--shell-distance") shell = std::atof(next());
    else if (a == "--bba") bba_path = next();
    else if (a == "--max-error") target_text = next();
    else if (a == "--rounds") rounds = std::atoi(next());
    else if (a == "--cold-samples") cold_samples = std::atoi(next());
    else if (a == "--json") json_path = next();
    else if (a == "-h" || a == "--help") return Usage();
    else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "acl_compare: unknown option %s\n", a.c_str());
      return Usage();
    } else if (clip_path.empty()) clip_path = a;
    else return Usage();
  }
  if (clip_path.empty() || rounds < 1 || cold_samples < 0) return Usage();

  auto loaded = tools::LoadSkeletalClip(clip_path, gltf_fps);
  if (!loaded.ok()) {
    std::fprintf(stderr, "acl_compare: %s\n", loaded.error().ToString().c_str());
    return 1;
  }
  const tools::SkeletalClip& clip = *loaded;
  const scene::Skeleton& skel = clip.skeleton;
  const size_t frames = clip.motion.frames.size();
  const size_t nbones = skel.bones.size();
  if (frames < 2) {
    std::fprintf(stderr, "acl_compare: %s: %zu frame(s); need at least 2\n", clip_path.c_str(), frames);
    return 1;
  }
  const double fps = clip.motion.fps();
  const double duration = static_cast<double>(frames) * clip.motion.frame_time;
  const double height = skel.Height();
  if (!target_text.empty()) {
    const bool pct = target_text.back() == '%';
    target_error = std::atof(target_text.c_str()) * (pct ? height / 100.0 : 1.0);
    if (!(target_error > 0)) {
      std::fprintf(stderr, "acl_compare: --max-error %s: expected a positive number (model units) or N%% of the height\n", target_text.c_str());
      return 2;
    }
  }
  size_t animated = 0;
  for (const auto& b : skel.bones) animated += b.animated != 0;

  // Tracks: every bone but End Sites; parents are never End Sites.
  std::vector<int> track_of(nbones, -1);
  std::vector<size_t> bone_of;
  for (size_t i = 0; i < nbones; ++i) {
    if (skel.bones[i].end_site) continue;
    track_of[i] = static_cast<int>(bone_of.size());
    bone_of.push_back(i);
  }
  const uint32_t ntracks = static_cast<uint32_t>(bone_of.size());

  // Source local transforms (double) and world joint positions.
  std::vector<std::vector<Qvv>> src_local(frames, std::vector<Qvv>(nbones));
  std::vector<std::vector<glm::dvec3>> src_pos(frames);
  for (size_t f = 0; f < frames; ++f) {
    for (size_t i = 0; i < nbones; ++i) {
      if (!LocalQvv(skel.bones[i], clip.motion.frames[f][i], &src_local[f][i])) {
        std::fprintf(stderr, "acl_compare: %s: bone %s frame %zu: scale orientation with non-uniform scale is not a qvv transform\n",
                     clip_path.c_str(), skel.bones[i].name.c_str(), f);
        return 1;
      }
    }
    src_pos[f] = scene::JointPositions(skel, clip.motion.frames[f]);
  }

  acl::ansi_allocator allocator;
  acl::track_desc_transformf default_desc;
  const float use_shell = shell >= 0 ? static_cast<float>(shell) : default_desc.shell_distance;

  // The float floor: the source as ACL receives it (float qvvf), through our FK.
  ErrorAcc float_floor;
  {
    std::vector<Qvv> local(nbones);
    std::vector<glm::dvec3> pos;
    for (size_t f = 0; f < frames; ++f) {
      for (size_t i = 0; i < nbones; ++i) local[i] = track_of[i] >= 0 ? QvvOf(QvvfOf(src_local[f][i])) : src_local[f][i];
      JointPositionsOfLocals(skel, local, &pos);
      float_floor.Add(skel, f, src_pos[f], pos);
    }
  }

  auto time_of = [&](size_t f) { return static_cast<float>(static_cast<double>(f) / fps); };
  acl::compression_settings settings = acl::get_default_compression_settings();
  acl::qvvf_transform_error_metric metric;
  settings.error_metric = &metric;

  // One ACL compression at `prec`, decoded at every frame and measured by our FK.
  struct AclRun {
    acl::compressed_tracks* compressed = nullptr;
    size_t bytes = 0;
    double compress_s = 0.0;
    float precision = 0.0F;
    ErrorAcc err;
  };
  auto run_acl = [&](float prec, AclRun* out) -> bool {
    acl::track_array_qvvf raw(allocator, ntracks);
    for (uint32_t t = 0; t < ntracks; ++t) {
      const scene::Bone& b = skel.bones[bone_of[t]];
      acl::track_desc_transformf desc;
      desc.output_index = t;
      desc.parent_index = b.parent >= 0 ? static_cast<uint32_t>(track_of[static_cast<size_t>(b.parent)]) : acl::k_invalid_track_index;
      desc.precision = prec;
      desc.shell_distance = use_shell;
      acl::track_qvvf track = acl::track_qvvf::make_reserve(desc, allocator, static_cast<uint32_t>(frames), static_cast<float>(fps));
      for (size_t f = 0; f < frames; ++f) track[static_cast<uint32_t>(f)] = QvvfOf(src_local[f][bone_of[t]]);
      raw[t] = std::move(track);
    }
    acl::output_stats stats;
    acl::compressed_tracks* compressed = nullptr;
    const double c0 = ThreadCpuSeconds();
    const acl::error_result r = acl::compress_track_list(allocator, raw, settings, compressed, stats);
    out->compress_s = ThreadCpuSeconds() - c0;
    if (r.any() || compressed == nullptr) {
      std::fprintf(stderr, "acl_compare: ACL compression failed (precision %g): %s\n", static_cast<double>(prec), r.c_str());
      return false;
    }
    out->compressed = compressed;
    out->bytes = compressed->get_size();
    out->precision = prec;
    acl::decompression_context<acl::default_transform_decompression_settings> c;
    if (!c.initialize(*compressed)) {
      std::fprintf(stderr, "acl_compare: ACL decompression context refused the clip\n");
      return false;
    }
    std::vector<rtm::qvvf> pose(ntracks, rtm::qvv_identity());
    PoseWriter w(&pose);
    std::vector<Qvv> local(nbones);
    std::vector<glm::dvec3> pos;
    out->err = ErrorAcc{};
    for (size_t f = 0; f < frames; ++f) {
      c.seek(time_of(f), acl::sample_rounding_policy::none);
      c.decompress_tracks(w);
      for (size_t i = 0; i < nbones; ++i) local[i] = track_of[i] >= 0 ? QvvOf(pose[static_cast<size_t>(track_of[i])]) : src_local[f][i];
      JointPositionsOfLocals(skel, local, &pos);
      out->err.Add(skel, f, src_pos[f], pos);
    }
    return true;
  };
  auto release = [&](AclRun* run) {
    if (run->compressed) allocator.deallocate(run->compressed, run->compressed->get_size());
    run->compressed = nullptr;
  };

  AclRun best;
  nlohmann::json search = nlohmann::json::array();
  if (target_error < 0) {
    if (!run_acl(precision >= 0 ? static_cast<float>(precision) : default_desc.precision, &best)) return 1;
  } else {
    // Error-targeted ACL: bisection over log2(precision) for the largest precision whose
    // measured max error (every joint, End Sites included) is within the target; the smallest
    // clip among every evaluated point that meets it is kept.
    double lo = std::log2(target_error) - 12.0, hi = std::log2(target_error) + 4.0;
    for (int it = 0; it < 16; ++it) {
      const double mid = 0.5 * (lo + hi);
      AclRun r;
      if (!run_acl(static_cast<float>(std::exp2(mid)), &r)) return 1;
      const bool ok = r.err.max_all <= target_error;
      search.push_back({{"precision", r.precision}, {"bytes", r.bytes}, {"max_err", r.err.max_all}});
      (ok ? lo : hi) = mid;
      if (ok && (!best.compressed || r.bytes < best.bytes)) {
        release(&best);
        best = r;
      } else {
        release(&r);
      }
    }
    if (!best.compressed) {
      std::fprintf(stderr, "acl_compare: ACL reaches no max error <= %g (smallest precision tried %g)\n", target_error, std::exp2(lo));
      return 1;
    }
  }
  acl::compressed_tracks* compressed = best.compressed;
  const size_t acl_bytes = best.bytes;
  const double compress_s = best.compress_s;
  const float use_precision = best.precision;
  const ErrorAcc& acl_err = best.err;

  // The context the speed runs use.
  acl::decompression_context<acl::default_transform_decompression_settings> ctx;
  if (!ctx.initialize(*compressed)) {
    std::fprintf(stderr, "acl_compare: ACL decompression context refused the clip\n");
    return 1;
  }
  std::vector<rtm::qvvf> acl_pose(ntracks, rtm::qvv_identity());
  PoseWriter writer(&acl_pose);

  // bonestream: the .bba file, its error by the same accumulator, its decode.
  bool have_bba = !bba_path.empty();
  codec::BbaFile bba;
  size_t bba_bytes = 0, bba_stream_bytes = 0;
  ErrorAcc bba_err;
  double bba_compare_max = -1.0;
  if (have_bba) {
    std::ifstream in(bba_path, std::ios::binary);
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) {
      std::fprintf(stderr, "acl_compare: cannot read %s\n", bba_path.c_str());
      return 3;
    }
    auto parsed = codec::ParseBbaFile(bytes.data(), bytes.size(), bba_path);
    if (!parsed.ok()) {
      std::fprintf(stderr, "acl_compare: %s\n", parsed.error().ToString().c_str());
      return 1;
    }
    bba = std::move(*parsed);
    bba_bytes = bytes.size();
    for (const auto& u : bba.units) bba_stream_bytes += u.bytes.size();
    auto decoded = scene::DecodeBbaToClip(bba);
    if (!decoded.ok()) {
      std::fprintf(stderr, "acl_compare: %s: %s\n", bba_path.c_str(), decoded.error().ToString().c_str());
      return 1;
    }
    if (decoded->motion.frames.size() != frames || decoded->skeleton.bones.size() != nbones) {
      std::fprintf(stderr, "acl_compare: %s: %zu frames of %zu bones, the clip has %zu of %zu (not its encode?)\n", bba_path.c_str(),
                   decoded->motion.frames.size(), decoded->skeleton.bones.size(), frames, nbones);
      return 1;
    }
    for (size_t f = 0; f < frames; ++f) bba_err.Add(skel, f, src_pos[f], scene::JointPositions(skel, decoded->motion.frames[f]));
    bba_compare_max = scene::CompareMotions(skel, clip.motion, decoded->motion).max_err;
  }

  // Warm decode, rounds alternating.
  std::vector<double> acl_round, bba_round;
  size_t bba_frames_out = 0;
  codec::BbaDecodedFrame frame;
  for (int k = 0; k < rounds; ++k) {
    const double t0 = ThreadCpuSeconds();
    for (size_t f = 0; f < frames; ++f) {
      ctx.seek(time_of(f), acl::sample_rounding_policy::none);
      ctx.decompress_tracks(writer);
    }
    const double t1 = ThreadCpuSeconds();
    acl_round.push_back(t1 - t0);
    if (have_bba) {
      const double b0 = ThreadCpuSeconds();
      codec::BbaDecoder dec;
      (void)dec.Init(bba.header);
      size_t n = 0;
      for (const auto& u : bba.units) {
        (void)dec.SendUnit(u);
        while (dec.ReceiveFrame(&frame) == codec::BbaReceiveStatus::kFrame) ++n;
      }
      dec.Flush();
      while (dec.ReceiveFrame(&frame) == codec::BbaReceiveStatus::kFrame) ++n;
      bba_round.push_back(ThreadCpuSeconds() - b0);
      bba_frames_out = n;
    }
  }
  volatile float sink = rtm::quat_get_x(acl_pose[0].rotation);
  (void)sink;

  // Cold ACL decode: one pose after evicting the compressed clip and the context.
  std::vector<double> cold_ns;
  for (int k = 0; k < cold_samples; ++k) {
    const size_t f = static_cast<size_t>((static_cast<uint64_t>(k) * 7919u) % frames);
    Flush(compressed, acl_bytes);
    Flush(&ctx, sizeof(ctx));
    Flush(acl_pose.data(), acl_pose.size() * sizeof(rtm::qvvf));
    const auto t0 = std::chrono::steady_clock::now();
    ctx.seek(time_of(f), acl::sample_rounding_policy::none);
    ctx.decompress_tracks(writer);
    const auto t1 = std::chrono::steady_clock::now();
    cold_ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
  }

  auto speed = [&](const std::vector<double>& secs, size_t poses) {
    const double med = Median(secs), best = secs.empty() ? 0.0 : *std::min_element(secs.begin(), secs.end());
    const double p = static_cast<double>(poses);
    return nlohmann::json{{"rounds", secs.size()},
                          {"poses_per_round", poses},
                          {"median_s", med},
                          {"best_s", best},
                          {"poses_per_s_median", med > 0 ? p / med : 0.0},
                          {"poses_per_s_best", best > 0 ? p / best : 0.0},
                          {"bone_samples_per_s_median", med > 0 ? p * static_cast<double>(animated) / med : 0.0},
                          {"bone_samples_per_s_best", best > 0 ? p * static_cast<double>(animated) / best : 0.0}};
  };

  const double kbps_of = 8.0 / duration / 1000.0;
  nlohmann::json doc;
  doc["clip"] = clip_path;
  doc["frames"] = frames;
  doc["fps"] = fps;
  doc["duration_s"] = duration;
  doc["bones"] = nbones;
  doc["animated_bones"] = animated;
  doc["height"] = height;
  doc["error_metric"] = "world joint positions by bonestream FK, every joint incl. End Sites, max over frames (SPEC.md 7.2)";
  nlohmann::json acl_doc;
  acl_doc["version"] = std::to_string(ACL_VERSION_MAJOR) + "." + std::to_string(ACL_VERSION_MINOR) + "." + std::to_string(ACL_VERSION_PATCH);
  acl_doc["tracks"] = ntracks;
  acl_doc["precision"] = use_precision;
  acl_doc["shell_distance"] = use_shell;
  acl_doc["settings"] = "get_default_compression_settings(): level automatic, rotation quatf_drop_w_variable, translation/scale vector3f_variable; qvvf_transform_error_metric";
  acl_doc["compression_level"] = acl::get_compression_level_name(settings.level);
  acl_doc["bytes"] = acl_bytes;
  acl_doc["kbps"] = static_cast<double>(acl_bytes) * kbps_of;
  acl_doc["compress_cpu_s"] = compress_s;
  if (target_error >= 0) {
    acl_doc["target_error"] = target_error;
    acl_doc["precision_search"] = search;
  }
  acl_doc["error"] = acl_err.Json(skel, height);
  acl_doc["float_floor_error"] = float_floor.Json(skel, height);
  acl_doc["decode_warm"] = speed(acl_round, frames);
  acl_doc["decode_cold_ns_per_pose_median"] = Median(cold_ns);
  const double cold_med = Median(cold_ns);
  acl_doc["decode_cold_bone_samples_per_s"] = cold_med > 0 ? 1e9 * static_cast<double>(animated) / cold_med : 0.0;
#ifndef ACL_COMPARE_CLFLUSH
  acl_doc["decode_cold_note"] = "no clflush on this architecture: the cold figure is warm";
#endif
  doc["acl"] = acl_doc;
  if (have_bba) {
    nlohmann::json b;
    b["file"] = bba_path;
    b["bytes"] = bba_bytes;
    b["kbps"] = static_cast<double>(bba_bytes) * kbps_of;
    // The model record (the skeleton, or an .sbm model) travels in the .bba file; ACL's clip
    // carries no skeleton (the engine has it), so the size without it is reported as well.
    b["model_bytes"] = bba.model.bytes.size();
    b["kbps_no_model"] = static_cast<double>(bba_bytes - std::min(bba_bytes, bba.model.bytes.size())) * kbps_of;
    b["stream_bytes"] = bba_stream_bytes;
    b["stream_kbps"] = static_cast<double>(bba_stream_bytes) * kbps_of;
    b["error"] = bba_err.Json(skel, height);
    b["compare_motions_max_err"] = bba_compare_max;  // the project's own CompareMotions: must equal error.max_err
    b["decode_warm"] = speed(bba_round, bba_frames_out);
    b["entropy_coder"] = codec::EntropyCoderName(bba.header.entropy_coder);
    doc["bonestream"] = b;
    doc["size_ratio_file"] = static_cast<double>(bba_bytes) / static_cast<double>(acl_bytes);
    const double am = Median(acl_round), bm = Median(bba_round);
    doc["decode_ratio_median"] = bm > 0 && am > 0 ? (static_cast<double>(bba_frames_out) / bm) / (static_cast<double>(frames) / am) : 0.0;
  }
  allocator.deallocate(compressed, compressed->get_size());

  const std::string text = doc.dump(2) + "\n";
  if (json_path.empty() || json_path == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
  } else {
    std::ofstream out(json_path, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.good()) {
      std::fprintf(stderr, "acl_compare: cannot write %s\n", json_path.c_str());
      return 3;
    }
  }
  return 0;
}
