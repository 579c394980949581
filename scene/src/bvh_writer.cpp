// BvhWriter (bvh_writer.hpp): the hierarchy with each joint's channel layout, and data rows.
#include "bonestream/scene/bvh_writer.hpp"

#include <algorithm>
#include <cstdio>

#include "bvh_channels.hpp"

namespace bonestream::scene {
using namespace bvh;
namespace {

void AppendNumber(std::string* out, double v) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  if (ec == std::errc()) {
    out->append(buf, ptr);
  } else {
    out->append("0");
  }
}

void AppendFixed(std::string* out, double v, int decimals) {
  char buf[512];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed, decimals);
  if (ec == std::errc()) {
    out->append(buf, ptr);
  } else {
    AppendNumber(out, v);
  }
}

// The channels FormatBvh writes for `b`: its own when the skeleton has a BVH layout (some
// bone has channels; an empty list is then "CHANNELS 0"), else translation channels for a
// root or a bone that animates translation, plus the three rotation channels of its order
// (a static order "ABCs" is written as the rotating "CBAr").
std::vector<BvhChannel> ChannelsToWrite(const Bone& b, bool root, bool has_layout) {
  if (has_layout) return b.channels;
  std::vector<BvhChannel> ch;
  const bool translates = (b.animated & 0x7) != 0 || root;
  if (translates) ch = {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition};
  std::string name = RotationOrderName(b.rotation_order);
  if (name.size() == 4) {
    std::array<char, 3> axes = {name[0], name[1], name[2]};
    if (name[3] == 's') std::swap(axes[0], axes[2]);
    for (char a : axes) ch.push_back(static_cast<BvhChannel>(static_cast<int>(BvhChannel::kXrotation) + (a - 'X')));
  }
  return ch;
}

struct WriteJoint {
  int bone;
  std::vector<BvhChannel> channels;
  int channel_order;      // the rotating order of the rotation channels (padded)
  bool direct;            // rotation values are the bone's own angles (no conversion)
};


}  // namespace

class BvhWriter::Layout {
 public:
  Layout(const Skeleton& s, int decimals) : s_(s), decimals_(std::clamp(decimals, 0, 17)) {
    children_.resize(s.bones.size());
    for (const Bone& b : s.bones) has_layout_ = has_layout_ || !b.channels.empty();
    for (size_t i = 0; i < s.bones.size(); ++i) {
      const int p = s.bones[i].parent;
      if (p >= 0 && p < static_cast<int>(i)) children_[static_cast<size_t>(p)].push_back(static_cast<int>(i));
    }
    out_ = "HIERARCHY\n";
    for (size_t i = 0; i < s_.bones.size(); ++i) {
      const int p = s_.bones[i].parent;
      if (!(p >= 0 && p < static_cast<int>(i))) Joint(static_cast<int>(i), 0, true);
    }
    hierarchy_ = std::move(out_);
  }

  std::string Header(size_t frames, double frame_time) const {
    std::string out = hierarchy_ + "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: ";
    char ft[64];
    std::snprintf(ft, sizeof(ft), "%.7g", frame_time);
    out += ft;
    out += "\n";
    return out;
  }

  void AppendFrame(const Pose& pose, std::string* out) const {
    static const codec::BoneValues kZero{};
    std::string& o = *out;
    {
      bool first = true;
      for (const WriteJoint& j : joints_) {
        const Bone& b = s_.bones[static_cast<size_t>(j.bone)];
        const codec::BoneValues& v = static_cast<size_t>(j.bone) < pose.size() ? pose[static_cast<size_t>(j.bone)] : kZero;
        glm::dvec3 angles(v[codec::kRa], v[codec::kRb], v[codec::kRc]);
        if (!j.direct) {
          const glm::dquat q = b.rest.rotation * EulerToQuat(angles, b.rotation_order);
          angles = QuatToEuler(q, j.channel_order);
        }
        int r = 0;
        for (BvhChannel c : j.channels) {
          if (!first) o.push_back(' ');
          first = false;
          if (IsRotation(c)) {
            AppendFixed(&o, angles[r++] * kRadToDeg, decimals_);
          } else {
            AppendFixed(&o, v[static_cast<size_t>(codec::kTx + AxisOf(c))], decimals_);
          }
        }
      }
      o.push_back('\n');
    }
  }

 private:
  void Indent(int depth) { out_.append(static_cast<size_t>(depth), '\t'); }

  void Offset(const Bone& b, int depth) {
    Indent(depth);
    out_ += "OFFSET ";
    AppendNumber(&out_, b.rest.translation.x);
    out_.push_back(' ');
    AppendNumber(&out_, b.rest.translation.y);
    out_.push_back(' ');
    AppendNumber(&out_, b.rest.translation.z);
    out_.push_back('\n');
  }

  void Joint(int index, int depth, bool root) {
    const Bone& b = s_.bones[static_cast<size_t>(index)];
    const std::vector<int>& kids = children_[static_cast<size_t>(index)];
    if (b.end_site && kids.empty() && !root) {
      Indent(depth);
      out_ += "End Site\n";
      Indent(depth);
      out_ += "{\n";
      Offset(b, depth + 1);
      Indent(depth);
      out_ += "}\n";
      return;
    }
    Indent(depth);
    out_ += root ? "ROOT " : "JOINT ";
    out_ += b.name.empty() ? "joint" + std::to_string(index) : b.name;
    out_ += "\n";
    Indent(depth);
    out_ += "{\n";
    Offset(b, depth + 1);
    WriteJoint j;
    j.bone = index;
    j.channels = ChannelsToWrite(b, root, has_layout_);
    std::vector<int> rot_axes;
    for (BvhChannel c : j.channels) {
      if (IsRotation(c)) rot_axes.push_back(AxisOf(c));
    }
    Result<int> order = OrderOfRotationAxes(rot_axes);
    j.channel_order = order.ok() ? *order : b.rotation_order;
    const glm::dquat& rr = b.rest.rotation;
    const bool rest_identity = rr.w == 1.0 && rr.x == 0.0 && rr.y == 0.0 && rr.z == 0.0;
    j.direct = rest_identity && order.ok() && j.channel_order == b.rotation_order;
    Indent(depth + 1);
    out_ += "CHANNELS " + std::to_string(j.channels.size());
    for (BvhChannel c : j.channels) {
      out_.push_back(' ');
      out_ += ChannelName(c);
    }
    out_ += "\n";
    joints_.push_back(std::move(j));
    for (int k : kids) Joint(k, depth + 1, false);
    Indent(depth);
    out_ += "}\n";
  }

  Skeleton s_;
  int decimals_;
  bool has_layout_ = false;
  std::vector<std::vector<int>> children_;
  std::vector<WriteJoint> joints_;
  std::string out_;
  std::string hierarchy_;
};

BvhWriter::BvhWriter(const Skeleton& skeleton, int decimals) : layout_(std::make_unique<Layout>(skeleton, decimals)) {}
BvhWriter::BvhWriter(BvhWriter&&) noexcept = default;
BvhWriter& BvhWriter::operator=(BvhWriter&&) noexcept = default;
BvhWriter::~BvhWriter() = default;

std::string BvhWriter::Header(size_t frames, double frame_time) const { return layout_->Header(frames, frame_time); }
void BvhWriter::AppendFrame(const Pose& pose, std::string* out) const { layout_->AppendFrame(pose, out); }

}  // namespace bonestream::scene
