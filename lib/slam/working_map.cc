// Working map bookkeeping (see working_map.h).
#include "slam/working_map.h"

#include "features/orb_extractor.h"
#include "util/dense_id_set.h"

#include <algorithm>
#include <cstring>

namespace inspectmap::slam {

void WorkingMap::AddObservation(int64_t lm_id, int64_t kf_id, int kp) {
  auto lm = landmarks.find(lm_id);
  auto kf = keyframes.find(kf_id);
  if (lm == landmarks.end() || kf == keyframes.end()) return;
  lm->second.observations[kf_id] = kp;
  kf->second.point_ids[kp] = lm_id;
}

void WorkingMap::RemoveObservation(int64_t lm_id, int64_t kf_id) {
  auto lm = landmarks.find(lm_id);
  if (lm == landmarks.end()) return;
  auto obs = lm->second.observations.find(kf_id);
  if (obs == lm->second.observations.end()) return;
  auto kf = keyframes.find(kf_id);
  if (kf != keyframes.end()) kf->second.point_ids[obs->second] = -1;
  lm->second.observations.erase(obs);
  if (lm->second.observations.empty()) landmarks.erase(lm);
}

void WorkingMap::RemoveLandmark(int64_t lm_id) {
  auto lm = landmarks.find(lm_id);
  if (lm == landmarks.end()) return;
  for (const auto& [kf_id, kp] : lm->second.observations) {
    auto kf = keyframes.find(kf_id);
    if (kf != keyframes.end() && kf->second.point_ids[kp] == lm_id) kf->second.point_ids[kp] = -1;
  }
  landmarks.erase(lm);
}

void WorkingMap::ReplaceLandmark(int64_t old_id, int64_t keep_id) {
  if (old_id == keep_id) return;
  auto old_it = landmarks.find(old_id);
  auto keep_it = landmarks.find(keep_id);
  if (old_it == landmarks.end() || keep_it == landmarks.end()) return;
  Landmark& keep = keep_it->second;
  for (const auto& [kf_id, kp] : old_it->second.observations) {
    auto kf = keyframes.find(kf_id);
    if (kf == keyframes.end()) continue;
    if (keep.observations.count(kf_id)) {
      if (kf->second.point_ids[kp] == old_id) kf->second.point_ids[kp] = -1;
      continue;
    }
    keep.observations[kf_id] = kp;
    kf->second.point_ids[kp] = keep_id;
  }
  keep.visible += old_it->second.visible;
  keep.found += old_it->second.found;
  landmarks.erase(old_it);
}

void WorkingMap::UpdateCovisibility(int64_t kf_id) {
  auto it = keyframes.find(kf_id);
  if (it == keyframes.end()) return;
  Keyframe& kf = it->second;
  // The other keyframes of every landmark, counted by keyframe id (ids are small and
  // dense; a std::map of counts, or sorting the list of ids, cost more than the landmark
  // look-ups), then visited in increasing id order.
  DenseIdCounts counts(next_keyframe_id);
  for (int64_t lm_id : kf.point_ids) {
    if (lm_id < 0) continue;
    auto lm = landmarks.find(lm_id);
    if (lm == landmarks.end()) continue;
    for (const auto& [other, kp] : lm->second.observations)
      if (other != kf_id) counts.Add(other);
  }
  const std::vector<std::pair<int64_t, int>> counted = counts.ById();
  for (auto& [other, n] : kf.covisible) {
    auto o = keyframes.find(other);
    if (o != keyframes.end()) o->second.covisible.erase(kf_id);
  }
  kf.covisible.clear();
  for (const auto& [other, n] : counted) {
    // ORB-SLAM's covisibility threshold (15) suits 2000-point frames.
    if (n >= 5) {
      kf.covisible.emplace_hint(kf.covisible.end(), other, n);
      keyframes[other].covisible[kf_id] = n;
    }
  }
}

std::vector<int64_t> WorkingMap::BestCovisible(int64_t kf_id, int n) const {
  auto it = keyframes.find(kf_id);
  if (it == keyframes.end()) return {};
  std::vector<std::pair<int, int64_t>> order;
  for (const auto& [other, w] : it->second.covisible) order.emplace_back(w, other);
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second > b.second;
  });
  std::vector<int64_t> out;
  for (const auto& [w, id] : order) {
    if (static_cast<int>(out.size()) >= n) break;
    out.push_back(id);
  }
  return out;
}

void WorkingMap::UpdateDescriptor(int64_t lm_id) {
  auto it = landmarks.find(lm_id);
  if (it == landmarks.end()) return;
  Landmark& lm = it->second;
  std::vector<const uint8_t*> ds;
  for (const auto& [kf_id, kp] : lm.observations) {
    auto kf = keyframes.find(kf_id);
    if (kf == keyframes.end()) continue;
    ds.push_back(kf->second.descriptors.ptr<uint8_t>(kp));
  }
  if (ds.size() < 3) {
    if (!ds.empty()) std::memcpy(lm.descriptor.data(), ds.back(), 32);
    return;
  }
  // The median distance of each descriptor to the others (each pair's distance computed
  // once, one buffer): the one with the least median stays, the first of equals.
  const size_t n = ds.size();
  std::vector<int> table(n * n, 0), d;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) table[i * n + j] = table[j * n + i] = Hamming(ds[i], ds[j]);
  d.reserve(n);
  int best = -1, best_median = 1 << 30;
  for (size_t i = 0; i < n; ++i) {
    d.clear();
    for (size_t j = 0; j < n; ++j)
      if (j != i) d.push_back(table[i * n + j]);
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    if (d[d.size() / 2] < best_median) {
      best_median = d[d.size() / 2];
      best = static_cast<int>(i);
    }
  }
  std::memcpy(lm.descriptor.data(), ds[best], 32);
}

void ExportKeypoints(const Keyframe& kf, MapKeyframe* mk) {
  mk->keypoints.clear();
  mk->keypoints.reserve(kf.keypoints.size());
  for (size_t i = 0; i < kf.keypoints.size(); ++i) {
    MapKeypoint k;
    k.u = kf.keypoints[i].pt.x;
    k.v = kf.keypoints[i].pt.y;
    k.depth_m = kf.depth[i];
    k.octave = kf.keypoints[i].octave;
    k.point_id = kf.point_ids[i];
    mk->keypoints.push_back(k);
  }
  mk->descriptors.clear();
  if (kf.descriptors.rows == static_cast<int>(kf.keypoints.size())) mk->descriptors = OrbDescriptorRows(kf.descriptors);
}

MapPoint ExportLandmark(int64_t id, const Landmark& lm) {
  MapPoint p;
  p.id = id;
  p.position = lm.p_w;
  p.rgb = lm.rgb;
  p.descriptor = lm.descriptor;
  p.error_px = lm.error_px;
  for (const auto& [kf, kp] : lm.observations) p.observations.push_back({kf, kp});
  return p;
}

}  // namespace inspectmap::slam
