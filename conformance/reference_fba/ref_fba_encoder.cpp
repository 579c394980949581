// The reference FBA encoder (ref_fba_encoder.hpp). Section numbers: "sheet §n" is
// ../shared/reference/fba-bitstream-facts.md, "SPEC-FBA §n" is conformance/SPEC-FBA.md.
#include "ref_fba_encoder.hpp"

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <set>

#include "ref_arith_encoder.hpp"

namespace bonestream::conformance::reference_fba {

namespace {

constexpr uint32_t kObjectStartCode = 0x000001BA;
constexpr uint32_t kPlaneStartCode = 0x000001BB;
constexpr uint32_t kPlaneStartCodeOld = 0x00000103;
constexpr uint32_t kEndCode = 0x000001B1;
constexpr int kWidestRangeField = 31;  // every min/max field this encoder sends
constexpr int kRangeDelta = 60;        // sheet §9

// The closed-loop state of one parameter (a BAP or a low-level FAP).
struct Track {
  bool masked = false;
  bool ranged = false;  // has received min/max fields in some intra plane
  int64_t prev = 0;     // the decoder's reconstruction
  RefModel p_model;
};

// FAP 1 and 2 fields coded as symbols (SPEC-FBA §9.3): viseme select1, select2, blend,
// expression select1, intensity1, select2, intensity2.
constexpr int kHighFields = 7;

struct State {
  bool bap_started = false;  // a BAP intra part was written
  bool fap_started = false;
  int since_intra = 0;
  std::array<Track, kBaps> bap;
  std::array<Track, kFaps> fap;
  std::array<int64_t, kHighFields> high_prev{};  // FAP 1/2 fields as the decoder has them
  std::array<RefModel, kHighFields> high_model;
};

// Levels of a FAP 1/2 field: selects 14 or 6 (not quantized); blend and intensities
// (63 + q div 2) div q, 63 at q = 0.
int HighRange(int field, int q) {
  if (field == 0 || field == 1) return 14;
  if (field == 3 || field == 5) return 6;
  return q == 0 ? 63 : (63 + q / 2) / q;
}
int64_t HighStep(int field, int q) {
  if (field == 0 || field == 1 || field == 3 || field == 5) return 0;
  return std::max(q, 1);
}

// The viseme (fields 0..2) or expression (3..6) segment: intra a uniform symbol over 0..L,
// P a difference + L with the field's adaptive model of 2L + 1 symbols; then the flush.
std::string WriteHighSegment(RefBits* bits, State& st, int first, int last, const std::array<int32_t, kHighFields>& v, bool intra,
                             int q, int number) {
  RefArithEncoder coder(bits);
  for (int i = first; i <= last; ++i) {
    const int range = HighRange(i, q);
    const int64_t step = HighStep(i, q);
    const size_t k = static_cast<size_t>(i);
    if (intra) {
      const int32_t level = RefQuant(v[k], step);
      if (level < 0 || level > range) {
        return "frame " + std::to_string(number) + ": FAP " + (i < 3 ? "1" : "2") + " field " + std::to_string(i) + " value " +
               std::to_string(v[k]) + " is outside 0.." + std::to_string(range) + " levels";
      }
      coder.Symbol(level, RefModel(range + 1));
      st.high_prev[k] = RefDequant(level, step);
      st.high_model[k] = RefModel(2 * range + 1);
    } else {
      const int32_t d = RefQuant(v[k] - st.high_prev[k], step);
      coder.Symbol(d + range, st.high_model[k]);
      st.high_model[k].Update(d + range);
      st.high_prev[k] += RefDequant(d, step);
    }
  }
  coder.Flush();
  return "";
}

std::array<int32_t, kHighFields> HighFields(const RefFrame& f) {
  return {f.viseme[0], f.viseme[1], f.viseme[2], f.expression[0], f.expression[1], f.expression[2], f.expression[3]};
}

bool HighFitsP(const State& st, const RefFrame& f, int q) {
  const auto v = HighFields(f);
  for (int i = 0; i < kHighFields; ++i) {
    if (!f.fap_mask[i < 3 ? 0 : 1]) continue;
    const size_t k = static_cast<size_t>(i);
    if (std::abs(RefQuant(v[k] - st.high_prev[k], HighStep(i, q))) > HighRange(i, q)) return false;
  }
  return true;
}

int64_t BapStep(int bap, int q) { return static_cast<int64_t>(kBqp[static_cast<size_t>(bap - 1)]) * kBapPredScale[static_cast<size_t>(q)]; }
// Levels either side of 0 with the field 31 (sheet §9): (31 * 60) div scaler.
int BapBound(int q) { return kWidestRangeField * kRangeDelta / (q == 0 ? 1 : kBapPredScale[static_cast<size_t>(q)]); }
int64_t FapStep(int fap, int q) { return static_cast<int64_t>(kFapQp[static_cast<size_t>(fap - 1)]) * q; }
int FapBound(int q) { return kWidestRangeField * kRangeDelta / std::max(q, 1); }

// The parameters of a part in coding order: BAPs by group (sheet §7), FAPs 3..68 by number.
std::vector<int> BapOrder() {
  std::vector<int> order;
  for (const auto& g : BapGroups()) order.insert(order.end(), g.begin(), g.end());
  return order;
}
std::vector<int> FapOrder() {
  std::vector<int> order;
  for (int f = 3; f <= kFaps; ++f) order.push_back(f);
  return order;
}

class PlaneWriter {
 public:
  PlaneWriter(RefBits* bits, RefPlane* log) : bits_(bits), log_(log) {}
  void Bit(bool b) { bits_->Bit(b); }
  void Field(uint32_t v, int n) { bits_->Field(v, n); }
  // A field a checker reads back (offset relative to the plane until assembly).
  void Logged(uint32_t v, int n, std::string what) {
    log_->fields.push_back({bits_->size(), n, v, std::move(what)});
    bits_->Field(v, n);
  }
  RefBits* bits() { return bits_; }

 private:
  RefBits* bits_;
  RefPlane* log_;
};

// One min/max array (sheet §9; FAPs: sheet §5.3): a marker bit before every 4th position of
// each group, then the 5-bit field of each coded parameter.
void WriteRangeArray(PlaneWriter& w, const std::vector<std::vector<int>>& groups, const std::array<Track, kBaps>* bap,
                     const std::array<Track, kFaps>* fap) {
  for (const auto& g : groups) {
    for (size_t j = 0; j < g.size(); ++j) {
      if (j % 4 == 0) w.Bit(true);
      const bool masked = bap ? (*bap)[static_cast<size_t>(g[j] - 1)].masked : (*fap)[static_cast<size_t>(g[j] - 1)].masked;
      if (masked) w.Field(kWidestRangeField, 5);
    }
  }
}

std::vector<std::vector<int>> FapRangeGroups() {  // FAP groups 2..10 (FAPs 3..68)
  std::vector<std::vector<int>> groups;
  for (int g = 1; g < kFapGroupCount; ++g) {
    std::vector<int> members;
    for (int f = kFapGroupFirst[static_cast<size_t>(g)]; f < kFapGroupFirst[static_cast<size_t>(g) + 1]; ++f) members.push_back(f);
    groups.push_back(members);
  }
  return groups;
}

// The four is_*_new_* flags and, when set, the four arrays (i_max, i_min, p_max, p_min, all
// fields 31). With keep_ranges the flags are 0000 when every coded parameter has ranges.
template <size_t N>
void WriteRanges(PlaneWriter& w, std::array<Track, N>& tracks, bool keep_ranges, const std::string& part,
                 const std::vector<std::vector<int>>& groups) {
  bool send = !keep_ranges;
  for (const Track& t : tracks) send = send || (t.masked && !t.ranged);
  w.Logged(send ? 0xF : 0x0, 4, part + "_range_flags");
  if (!send) return;
  for (int array = 0; array < 4; ++array) {
    if constexpr (N == kBaps) {
      WriteRangeArray(w, groups, &tracks, nullptr);
    } else {
      WriteRangeArray(w, groups, nullptr, &tracks);
    }
  }
  for (Track& t : tracks) t.ranged = t.ranged || t.masked;
}

// Codes the values of one part: an intra segment (uniform models) or a P segment (the
// adaptive P models), then the flush.
template <size_t N>
std::string WriteSegment(RefBits* bits, std::array<Track, N>& tracks, const std::vector<int>& order, const std::array<int32_t, N>& values,
                         bool intra, int bound, const std::function<int64_t(int)>& step, const std::string& what, int number) {
  RefArithEncoder coder(bits);
  for (int p : order) {
    Track& t = tracks[static_cast<size_t>(p - 1)];
    if (!t.masked) continue;
    const int64_t v = values[static_cast<size_t>(p - 1)];
    if (intra) {
      const int32_t level = RefQuant(v, step(p));
      if (std::abs(level) > bound) {
        return "frame " + std::to_string(number) + ": " + what + " " + std::to_string(p) + " value " + std::to_string(v) +
               " is beyond +-" + std::to_string(bound) + " levels of step " + std::to_string(step(p));
      }
      coder.Symbol(level + bound, RefModel(2 * bound + 1));
      t.prev = RefDequant(level, step(p));
      t.p_model = RefModel(2 * bound + 1);
    } else {
      const int32_t d = RefQuant(v - t.prev, step(p));
      const int s = d + bound;
      coder.Symbol(s, t.p_model);
      t.p_model.Update(s);
      t.prev += RefDequant(d, step(p));
    }
  }
  coder.Flush();
  return "";
}

template <size_t N>
bool FitsP(const std::array<Track, N>& tracks, const std::array<int32_t, N>& values, int bound, const std::function<int64_t(int)>& step) {
  for (size_t i = 0; i < N; ++i) {
    if (tracks[i].masked && std::abs(RefQuant(values[i] - tracks[i].prev, step(static_cast<int>(i) + 1))) > bound) return false;
  }
  return true;
}

std::string EncodePlane(const RefFrame& f, int skip, const RefOptions& o, State& st, RefBits* bits, RefPlane* log, RefFrame* recon) {
  int mask = o.object_mask;
  if (o.per_plane_mask && o.object_mask == 3) {
    bool any_fap = false, any_bap = false;
    for (uint8_t m : f.fap_mask) any_fap = any_fap || m;
    for (uint8_t m : f.bap_mask) any_bap = any_bap || m;
    if (any_fap != any_bap) mask = any_fap ? 1 : 2;
  }
  const bool has_fap = (mask & 1) != 0, has_bap = (mask & 2) != 0;
  const auto bap_step = [&](int b) { return BapStep(b, o.bap_quant); };
  const auto fap_step = [&](int p) { return FapStep(p, o.fap_quant); };
  const int bap_bound = BapBound(o.bap_quant), fap_bound = FapBound(o.fap_quant);

  bool mask_change = false;
  for (size_t i = 0; i < kBaps; ++i) mask_change = mask_change || (has_bap && (f.bap_mask[i] != 0) != st.bap[i].masked);
  for (size_t i = 0; i < kFaps; ++i) mask_change = mask_change || (has_fap && (f.fap_mask[i] != 0) != st.fap[i].masked);
  bool intra = (has_bap && !st.bap_started) || (has_fap && !st.fap_started) || mask_change ||
               (o.intra_period > 0 && st.since_intra >= o.intra_period);
  if (!intra && has_bap && !FitsP(st.bap, f.bap, bap_bound, bap_step)) intra = true;  // no escape (sheet §8.4)
  if (!intra && has_fap && (!FitsP(st.fap, f.fap, fap_bound, fap_step) || !HighFitsP(st, f, o.fap_quant))) intra = true;
  if (intra) {
    st.bap_started = st.bap_started || has_bap;
    st.fap_started = st.fap_started || has_fap;
  }
  st.since_intra = intra ? 1 : st.since_intra + 1;
  log->number = f.number;
  log->intra = intra;
  log->skip = skip;
  log->object_mask = mask;

  PlaneWriter w(bits, log);
  // fba_object_plane_header (sheet §4): the temporal fields once, whatever the mask.
  w.Bit(intra);
  w.Logged(static_cast<uint32_t>(mask), 2, "fba_object_mask");
  if (intra) {
    if (o.frame_rate > 0) {
      w.Logged(1, 1, "is_frame_rate");
      w.Field(static_cast<uint32_t>(o.frame_rate), 8);
      w.Field(static_cast<uint32_t>(o.frame_rate_sixteenths), 4);
      w.Bit(false);  // frequency_offset
    } else {
      w.Logged(0, 1, "is_frame_rate");
    }
    if (o.time_code) {
      const int seconds = f.number / std::max(o.frame_rate, 1);
      w.Logged(1, 1, "is_time_code");
      w.Field(static_cast<uint32_t>(seconds / 3600 % 32), 5);
      w.Field(static_cast<uint32_t>(seconds / 60 % 60), 6);
      w.Bit(true);  // marker
      w.Field(static_cast<uint32_t>(seconds % 60), 6);
    } else {
      w.Bit(false);
    }
  }
  if (skip > 0) {
    w.Bit(true);
    int left = skip;
    for (; left >= 15; left -= 15) w.Logged(15, 4, "skip_chunk");
    w.Logged(static_cast<uint32_t>(left), 4, "skip_chunk");
  } else {
    w.Bit(false);
  }

  if (has_fap) {  // the FAP part comes first (sheet §5)
    for (int flag : {f.viseme[3], f.expression[4], f.expression[5]}) {
      if (flag != 0 && flag != 1) return "frame " + std::to_string(f.number) + ": a FAP 1/2 flag is not 0 or 1";
    }
    if (intra) {
      w.Field(static_cast<uint32_t>(o.fap_quant), 5);
      for (int g = 0; g < kFapGroupCount; ++g) {
        const int first = kFapGroupFirst[static_cast<size_t>(g)], end = kFapGroupFirst[static_cast<size_t>(g) + 1];
        int set = 0;
        for (int p = first; p < end; ++p) set += f.fap_mask[static_cast<size_t>(p - 1)] ? 1 : 0;
        const int type = set == 0 ? 0 : set == end - first ? 3 : o.fap_mask_type_2 ? 2 : 1;
        w.Bit(true);
        w.Logged(static_cast<uint32_t>(type), 2, "fap_mask_type g" + std::to_string(g + 1));
        if (type == 1 || type == 2) {
          for (int p = first; p < end; ++p) w.Bit(f.fap_mask[static_cast<size_t>(p - 1)] != 0);
        }
      }
      w.Bit(false);  // suggested_gender
      w.Bit(false);  // coding_type 0
      for (size_t i = 0; i < kFaps; ++i) st.fap[i].masked = f.fap_mask[i] != 0;
      WriteRanges(w, st.fap, o.keep_ranges, "fap", FapRangeGroups());
    }
    // the viseme segment and viseme_def, the expression segment, init_face and
    // expression_def, then the low-level segment (always there)
    if (st.fap[0].masked) {
      const std::string e = WriteHighSegment(bits, st, 0, 2, HighFields(f), intra, o.fap_quant, f.number);
      if (!e.empty()) return e;
      w.Bit(f.viseme[3] != 0);
    }
    if (st.fap[1].masked) {
      const std::string e = WriteHighSegment(bits, st, 3, 6, HighFields(f), intra, o.fap_quant, f.number);
      if (!e.empty()) return e;
      w.Bit(f.expression[4] != 0);
      w.Bit(f.expression[5] != 0);
    }
    const std::string e = WriteSegment(bits, st.fap, FapOrder(), f.fap, intra, fap_bound, fap_step, "FAP", f.number);
    if (!e.empty()) return e;
  }
  if (has_bap) {
    if (intra) {
      w.Field(static_cast<uint32_t>(o.bap_quant), 5);
      int g_number = 0;
      for (const auto& g : BapGroups()) {
        ++g_number;
        int set = 0;
        for (int b : g) set += f.bap_mask[static_cast<size_t>(b - 1)] ? 1 : 0;
        const int type = set == 0 ? 0 : (set == static_cast<int>(g.size()) && !o.explicit_mask_types) ? 3 : 1;
        w.Bit(true);
        w.Logged(static_cast<uint32_t>(type), 2, "bap_mask_type g" + std::to_string(g_number));
        if (type == 1) {
          for (int b : g) w.Bit(f.bap_mask[static_cast<size_t>(b - 1)] != 0);
        }
      }
      w.Bit(false);  // suggested_gender
      w.Bit(false);  // coding_type 0: predictive
      for (size_t i = 0; i < kBaps; ++i) st.bap[i].masked = f.bap_mask[i] != 0;
      WriteRanges(w, st.bap, o.keep_ranges, "bap", BapGroups());
    }
    const std::string e = WriteSegment(bits, st.bap, BapOrder(), f.bap, intra, bap_bound, bap_step, "BAP", f.number);
    if (!e.empty()) return e;
  }

  // A part the plane does not carry is not output (its state stays for later planes).
  recon->number = f.number;
  for (size_t i = 0; i < kBaps; ++i) {
    recon->bap_mask[i] = has_bap && st.bap[i].masked ? 1 : 0;
    recon->bap[i] = recon->bap_mask[i] ? static_cast<int32_t>(st.bap[i].prev) : 0;
  }
  for (size_t i = 0; i < kFaps; ++i) {
    recon->fap_mask[i] = has_fap && st.fap[i].masked ? 1 : 0;
    recon->fap[i] = recon->fap_mask[i] && i >= 2 ? static_cast<int32_t>(st.fap[i].prev) : 0;
  }
  const auto& h = st.high_prev;
  if (recon->fap_mask[0]) recon->viseme = {static_cast<int32_t>(h[0]), static_cast<int32_t>(h[1]), static_cast<int32_t>(h[2]), f.viseme[3]};
  if (recon->fap_mask[1]) {
    recon->expression = {static_cast<int32_t>(h[3]), static_cast<int32_t>(h[4]), static_cast<int32_t>(h[5]),
                         static_cast<int32_t>(h[6]), f.expression[4], f.expression[5]};
  }
  return "";
}

}  // namespace

int32_t RefQuant(int64_t x, int64_t step) {
  if (step == 0) return static_cast<int32_t>(x);
  const int64_t half = step / 2;
  const int64_t magnitude = x < 0 ? -x : x;
  if (magnitude <= half) return 0;
  const int64_t level = (magnitude + half) / step;
  return static_cast<int32_t>(x < 0 ? -level : level);
}

int64_t RefDequant(int64_t level, int64_t step) { return step == 0 ? level : level * step; }

RefOutput RefEncode(const std::vector<RefFrame>& input, const RefOptions& o) {
  RefOutput out;
  if (o.object_mask < 1 || o.object_mask > 3) return {"object_mask must be 1, 2 or 3", {}, {}, {}};
  if (o.bap_quant < 0 || o.bap_quant > 31 || o.fap_quant < 0 || o.fap_quant > 31) return {"quant must be 0..31", {}, {}, {}};
  if (o.frame_rate < 0 || o.frame_rate > 255 || o.frame_rate_sixteenths < 0 || o.frame_rate_sixteenths > 15) {
    return {"frame_rate must be 0..255 and its sixteenths 0..15", {}, {}, {}};
  }
  if (input.empty()) return {"no frames", {}, {}, {}};
  // The first plane is frame 0 (SPEC-FBA §5.1): a later first frame gets a placeholder plane 0
  // that codes nothing.
  std::vector<RefFrame> frames;
  if (input.front().number > 0) frames.push_back(RefFrame{});
  for (const RefFrame& f : input) {
    if (!frames.empty() && f.number <= frames.back().number) return {"frame numbers must increase", {}, {}, {}};
    frames.push_back(f);
  }

  // Each plane is written on its own (nothing in a plane depends on where it lands).
  State st;
  std::vector<RefBits> plane_bits(frames.size());
  out.planes.resize(frames.size());
  out.recon.resize(frames.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    const int skip = k + 1 < frames.size() ? frames[k + 1].number - frames[k].number - 1 : 0;
    const std::string e = EncodePlane(frames[k], skip, o, st, &plane_bits[k], &out.planes[k], &out.recon[k]);
    if (!e.empty()) return {e, {}, {}, {}};
  }

  // Assembly: a plane start code wherever the byte-aligned look-ahead at a plane boundary
  // (sheet §3) would see a code that is not there (emulation, or the end code seen one plane
  // early, SPEC-FBA §5.3/§5.4); repeated until no boundary needs one.
  std::set<size_t> start_codes;
  for (;;) {
    RefBits stream;
    stream.Field(kObjectStartCode, 32);
    std::vector<size_t> boundary(frames.size());
    for (size_t k = 0; k < frames.size(); ++k) {
      boundary[k] = stream.size();
      if (start_codes.count(k)) {
        stream.StartCodeStuffing();
        stream.Field(kPlaneStartCode, 32);
      }
      out.planes[k].bit = stream.size();
      stream.Append(plane_bits[k]);
    }
    stream.StartCodeStuffing();
    stream.Field(kEndCode, 32);
    bool changed = false;
    for (size_t k = 0; k < frames.size(); ++k) {
      if (start_codes.count(k)) continue;
      const uint32_t seen = stream.LookAhead(boundary[k]);
      if (seen == kEndCode || seen == kPlaneStartCode || seen == kPlaneStartCodeOld) {
        start_codes.insert(k);
        changed = true;
      }
    }
    if (!changed) {
      out.bytes = stream.Bytes();
      break;
    }
  }
  for (size_t k = 0; k < frames.size(); ++k) {
    out.planes[k].start_code = start_codes.count(k) != 0;
    for (RefField& field : out.planes[k].fields) field.bit += out.planes[k].bit;
  }
  return out;
}

}  // namespace bonestream::conformance::reference_fba
