// BSDF folders (folder.h): manifest.json beside incident/NNNNNN.exr, each a
// one-direction BSDF file written by WriteBsdfFile (atomically).
#include "microscatter/bsdf/folder.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "file_internal.h"
#include "microscatter/bsdf/file.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"

namespace microscatter::bsdf {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kManifestFormat = "microscatter-bsdf-folder";
constexpr int kManifestVersion = 1;
constexpr const char* kManifestName = "manifest.json";
constexpr const char* kSliceFolder = "incident";

std::string ManifestPath(const std::string& folder) {
    return (fs::path(folder) / kManifestName).string();
}

bool SameIncident(const IncidentDirection& a, const IncidentDirection& b) {
    return a.theta_deg == b.theta_deg && a.phi_deg == b.phi_deg && a.from_below == b.from_below;
}

// What makes two headers describe different tables (not the date, the
// command line, the backend's device or the notes).
std::vector<std::string> CompareHeaders(const BsdfTable& a, const BsdfTable& b,
                                        const std::string& b_name) {
    std::vector<std::string> out;
    const BsdfMetadata& m = a.metadata;
    const BsdfMetadata& n = b.metadata;
    auto differ = [&](const char* what, const std::string& x, const std::string& y) {
        if (x != y) out.push_back(fmt::format("{}: {} here, {} in {}", what, x, y, b_name));
    };
    differ("geometry", m.geometry_source + " (hash " + m.geometry_hash + ")",
           n.geometry_source + " (hash " + n.geometry_hash + ")");
    differ("material", m.material, n.material);
    differ("mode", std::string(ModeName(m.mode)), std::string(ModeName(n.mode)));
    differ("boundary", std::string(BoundaryName(m.boundary)),
           std::string(BoundaryName(n.boundary)));
    differ("grid", fmt::format("{}x{}", a.grid.width, a.grid.height),
           fmt::format("{}x{}", b.grid.width, b.grid.height));
    differ("wavelengths", fmt::format("{}", fmt::join(a.wavelengths_nm, ",")),
           fmt::format("{}", fmt::join(b.wavelengths_nm, ",")));
    bool same_incident = a.incident.size() == b.incident.size();
    for (std::size_t k = 0; same_incident && k < a.incident.size(); ++k) {
        same_incident = SameIncident(a.incident[k], b.incident[k]);
    }
    if (!same_incident) {
        out.push_back(fmt::format("incident directions: {} here, {} (or other angles) in {}",
                                  a.incident.size(), b.incident.size(), b_name));
    }
    return out;
}

void WriteTextAtomically(const std::string& path, const std::string& text) {
    AtomicOutput out(path);
    {
        std::ofstream f(out.temp_path(), std::ios::binary | std::ios::trunc);
        f << text;
        f.flush();
        if (!f) throw IoError(fmt::format("{}: cannot write", path));
    }
    out.Commit();
}

json ManifestJson(const BsdfTable& header, const std::vector<RunSetting>& settings, Shard shard,
                  bool complete) {
    json s = json::array();
    for (const RunSetting& r : settings) s.push_back(json{{"name", r.name}, {"value", r.value}});
    BsdfTable h = header;
    h.slices.clear();
    return json{{"format", kManifestFormat},
                {"version", kManifestVersion},
                {"complete", complete},
                {"shard", {{"index", shard.index}, {"count", shard.count}}},
                {"files", std::string(kSliceFolder) + "/NNNNNN.exr: incident direction NNNNNN"},
                {"settings", s},
                {"table", detail::TableJsonText(h)}};
}

// The one-direction table of incident direction k.
BsdfTable DirectionTable(const BsdfTable& header, std::size_t k, std::vector<Slice> slices) {
    BsdfTable t;
    t.metadata = header.metadata;
    t.grid = header.grid;
    t.wavelengths_nm = header.wavelengths_nm;
    t.incident = {header.incident[k]};
    t.slices = std::move(slices);
    return t;
}

// The slices of direction k from its file, checked against the header.
std::vector<Slice> ReadDirection(const std::string& folder, const BsdfTable& header, std::size_t k,
                                 bool with_bins) {
    const std::string file = BsdfFolderSliceFile(folder, k);
    BsdfTable t = with_bins ? ReadBsdfFile(file) : ReadBsdfSummary(file);
    const std::vector<std::string> diff = CompareHeaders(DirectionTable(header, k, {}), t, file);
    if (!diff.empty()) {
        throw DataError(fmt::format("{}: not incident direction {} of the folder's table ({})",
                                    file, k, fmt::join(diff, "; ")));
    }
    return std::move(t.slices);
}

bool ParseUnsigned(std::string_view text, std::size_t& value) {
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, value);
    return ec == std::errc() && ptr == end && !text.empty();
}

}  // namespace

Shard ParseShard(std::string_view text) {
    const std::size_t slash = text.find('/');
    std::size_t k = 0, n = 0;
    const bool ok = slash != std::string_view::npos && ParseUnsigned(text.substr(0, slash), k) &&
                    ParseUnsigned(text.substr(slash + 1), n) && n >= 1 && k >= 1 && k <= n;
    if (!ok) {
        throw InvalidArgument(fmt::format(
            "--shard {}: expected K/N with 1 <= K <= N (this run computes every N-th incident "
            "direction, starting at the K-th)",
            text));
    }
    return Shard{k - 1, n};
}

bool IsBsdfFolder(const std::string& path) {
    std::error_code ec;
    return fs::is_directory(path, ec) && fs::is_regular_file(ManifestPath(path), ec);
}

std::string BsdfFolderSliceFile(const std::string& folder, std::size_t incident_index) {
    return (fs::path(folder) / kSliceFolder / fmt::format("{:06d}.exr", incident_index)).string();
}

namespace {

// The manifest; `present` filled when scan (a stat per direction).
BsdfFolderManifest ReadManifest(const std::string& path, bool scan) {
    const std::string file = ManifestPath(path);
    std::ifstream in(file, std::ios::binary);
    if (!in) throw IoError(fmt::format("{}: cannot open for reading", file));
    std::stringstream text;
    text << in.rdbuf();
    json root;
    try {
        root = json::parse(text.str());
    } catch (const json::exception& e) {
        throw DataError(fmt::format("{}: not valid JSON ({})", file, e.what()));
    }
    auto field = [&](const char* key) -> const json& {
        if (!root.is_object() || !root.contains(key)) {
            throw DataError(fmt::format("{}: field '{}' is missing", file, key));
        }
        return root[key];
    };
    if (field("format") != kManifestFormat) {
        throw DataError(fmt::format("{}: format is {}; expected \"{}\"", file,
                                    field("format").dump(), kManifestFormat));
    }
    if (field("version") != kManifestVersion) {
        throw DataError(fmt::format("{}: version {}; this reader supports {}", file,
                                    field("version").dump(), kManifestVersion));
    }
    BsdfFolderManifest m;
    try {
        m.complete = field("complete").get<bool>();
        m.shard.index = field("shard").at("index").get<std::size_t>();
        m.shard.count = field("shard").at("count").get<std::size_t>();
        for (const json& s : field("settings")) {
            m.settings.push_back(
                RunSetting{s.at("name").get<std::string>(), s.at("value").get<std::string>()});
        }
        m.header = detail::TableFromJsonText(file, field("table").get<std::string>());
    } catch (const json::exception& e) {
        throw DataError(fmt::format("{}: {}", file, e.what()));
    }
    if (m.shard.count < 1 || m.shard.index >= m.shard.count) {
        throw DataError(
            fmt::format("{}: shard {} of {} is not a shard", file, m.shard.index, m.shard.count));
    }
    const std::size_t n_slices = m.header.incident.size() * m.header.wavelengths_nm.size();
    if (root.contains("normalisation_factors")) {
        const json& f = root["normalisation_factors"];
        if (!f.is_array() || f.size() != n_slices) {
            throw DataError(fmt::format(
                "{}: normalisation_factors must list the {} slices' factors", file, n_slices));
        }
        m.normalisation_factors.reserve(n_slices);
        for (const json& v : f) {
            if (!v.is_number() || !(v.get<double>() >= 0.0)) {
                throw DataError(fmt::format("{}: normalisation_factors holds {}", file, v.dump()));
            }
            m.normalisation_factors.push_back(v.get<double>());
        }
    }
    if (!scan) return m;
    std::error_code ec;
    for (std::size_t k = 0; k < m.header.incident.size(); ++k) {
        if (m.shard.Holds(k) && fs::is_regular_file(BsdfFolderSliceFile(path, k), ec)) {
            m.present.push_back(k);
        }
    }
    return m;
}

}  // namespace

BsdfFolderManifest ReadBsdfFolderManifest(const std::string& path) {
    return ReadManifest(path, true);
}

std::vector<Slice> ReadBsdfFolderTerms(const std::string& path) {
    const BsdfFolderManifest m = ReadManifest(path, true);
    std::vector<Slice> out;
    for (const std::size_t k : m.present) {
        for (Slice& s : ReadDirection(path, m.header, k, false)) out.push_back(std::move(s));
    }
    return out;
}

std::vector<std::string> CompareRunSettings(const std::vector<RunSetting>& here,
                                            const std::vector<RunSetting>& there,
                                            const std::string& there_name) {
    std::vector<std::string> out;
    auto find = [](const std::vector<RunSetting>& list, const std::string& name) {
        return std::find_if(list.begin(), list.end(),
                            [&](const RunSetting& s) { return s.name == name; });
    };
    for (const RunSetting& s : here) {
        const auto t = find(there, s.name);
        if (t == there.end()) {
            out.push_back(fmt::format("{}: {} here, not set in {}", s.name, s.value, there_name));
        } else if (t->value != s.value) {
            out.push_back(
                fmt::format("{}: {} here, {} in {}", s.name, s.value, t->value, there_name));
        }
    }
    for (const RunSetting& t : there) {
        if (find(here, t.name) == here.end()) {
            out.push_back(fmt::format("{}: not set here, {} in {}", t.name, t.value, there_name));
        }
    }
    return out;
}

BsdfFolderWriter::BsdfFolderWriter(std::string path, const BsdfTable& header,
                                   std::vector<RunSetting> settings, Shard shard, bool resume)
    : path_(std::move(path)), header_(header), settings_(std::move(settings)), shard_(shard) {
    header_.slices.clear();
    std::error_code ec;
    if (!resume) {
        if (fs::exists(path_, ec)) {
            throw IoError(fmt::format("{}: already exists", path_));
        }
        fs::create_directories(fs::path(path_) / kSliceFolder, ec);
        if (ec) throw IoError(fmt::format("{}: cannot create ({})", path_, ec.message()));
        WriteManifest();
        return;
    }
    const BsdfFolderManifest m = ReadBsdfFolderManifest(path_);
    std::vector<std::string> diff = CompareHeaders(header_, m.header, path_);
    for (std::string& d : CompareRunSettings(settings_, m.settings, path_)) diff.push_back(d);
    if (m.shard.index != shard.index || m.shard.count != shard.count) {
        diff.push_back(fmt::format("--shard: {}/{} here, {}/{} in {}", shard.index + 1, shard.count,
                                   m.shard.index + 1, m.shard.count, path_));
    }
    if (!diff.empty()) {
        throw InvalidArgument(fmt::format("cannot resume {}: it is another run's ({})", path_,
                                          fmt::join(diff, "; ")));
    }
    // A write that was killed leaves its temporary file (a dot file).
    for (const auto& entry : fs::directory_iterator(fs::path(path_) / kSliceFolder, ec)) {
        const std::string name = entry.path().filename().string();
        if (!name.empty() && name[0] == '.') fs::remove(entry.path(), ec);
    }
    WriteManifest();  // this run's header (date, command line)
}

std::vector<std::size_t> BsdfFolderWriter::Missing() const {
    std::vector<std::size_t> out;
    std::error_code ec;
    for (std::size_t k = 0; k < header_.incident.size(); ++k) {
        if (shard_.Holds(k) && !fs::is_regular_file(BsdfFolderSliceFile(path_, k), ec)) {
            out.push_back(k);
        }
    }
    return out;
}

void BsdfFolderWriter::Write(std::size_t incident_index, const std::vector<Slice>& slices) const {
    WriteBsdfFile(BsdfFolderSliceFile(path_, incident_index),
                  DirectionTable(header_, incident_index, slices));
}

void BsdfFolderWriter::Complete(const BsdfTable& summary) {
    const std::vector<std::size_t> missing = Missing();
    if (!missing.empty()) {
        throw InvalidArgument(
            fmt::format("{}: {} incident directions are still missing", path_, missing.size()));
    }
    header_.metadata.notes = summary.metadata.notes;
    // Readers that open the folder lazily take the factors from here.
    factors_.clear();
    bool all_one = true;
    for (const Slice& s : summary.slices) all_one = all_one && s.normalisation_factor == 1.0;
    if (!all_one) {
        if (summary.slices.size() != header_.incident.size() * header_.wavelengths_nm.size()) {
            throw InvalidArgument(
                fmt::format("{}: completing a normalised table needs every slice's factor", path_));
        }
        for (const Slice& s : summary.slices) factors_.push_back(s.normalisation_factor);
    }
    complete_ = true;
    WriteManifest();
}

void BsdfFolderWriter::WriteManifest() const {
    json manifest = ManifestJson(header_, settings_, shard_, complete_);
    if (!factors_.empty()) manifest["normalisation_factors"] = factors_;
    WriteTextAtomically(ManifestPath(path_), manifest.dump(1) + "\n");
}

std::string_view LayoutName(Layout layout) {
    switch (layout) {
        case Layout::kAuto:
            return "auto";
        case Layout::kFile:
            return "file";
        case Layout::kFolder:
            return "folder";
    }
    return "?";
}

Layout ParseLayout(std::string_view name) {
    for (Layout l : {Layout::kAuto, Layout::kFile, Layout::kFolder}) {
        if (name == LayoutName(l)) return l;
    }
    throw InvalidArgument(
        fmt::format("--layout {}: allowed auto, file (one OpenEXR file), folder", name));
}

Layout ResolveLayout(Layout layout, const BsdfTable& header) {
    if (layout != Layout::kAuto) return layout;
    const double bytes = double(header.incident.size()) * double(header.wavelengths_nm.size()) *
                         double(header.grid.bin_count()) * 4.0 * sizeof(float);
    return bytes <= kLayoutFileBytes ? Layout::kFile : Layout::kFolder;
}

namespace detail {

BsdfTable ReadFolderTable(const std::string& path, bool with_bins) {
    const BsdfFolderManifest m = ReadBsdfFolderManifest(path);
    if (!m.shard.whole() || !m.complete) {
        throw DataError(fmt::format(
            "{}: {} ({} of {} incident directions there){}", path,
            m.shard.whole() ? "an unfinished run" : "one shard of a run", m.present.size(),
            m.header.incident.size(),
            m.shard.whole() ? ": finish it with the same bsdfgen run command and --resume"
                            : ": join the shards with bsdfgen merge"));
    }
    BsdfTable table = m.header;
    table.slices.reserve(table.incident.size() * table.wavelengths_nm.size());
    for (std::size_t k = 0; k < table.incident.size(); ++k) {
        for (Slice& s : ReadDirection(path, m.header, k, with_bins)) {
            table.slices.push_back(std::move(s));
        }
    }
    return table;
}

Slice ReadFolderSlice(const std::string& path, std::size_t incident_index,
                      std::size_t wavelength_index) {
    const BsdfFolderManifest m = ReadManifest(path, false);
    if (incident_index >= m.header.incident.size() ||
        wavelength_index >= m.header.wavelengths_nm.size()) {
        throw InvalidArgument(fmt::format(
            "{}: no slice (incident {}, wavelength {}); the folder has {} incident directions x "
            "{} wavelengths",
            path, incident_index, wavelength_index, m.header.incident.size(),
            m.header.wavelengths_nm.size()));
    }
    const std::string file = BsdfFolderSliceFile(path, incident_index);
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
        throw DataError(fmt::format("{}: incident direction {} is not computed yet ({} missing)",
                                    path, incident_index, file));
    }
    return ReadBsdfSlice(file, 0, wavelength_index);
}

}  // namespace detail

void PublishBsdfFolder(const std::string& folder, const std::string& path, Layout layout) {
    std::error_code ec;
    if (layout == Layout::kFile) {
        WriteBsdfFile(path, ReadBsdfFile(folder));  // atomic: replaces `path` only when whole
        fs::remove_all(folder, ec);
        return;
    }
    // A folder: the old result (file or folder) aside, the new one in, the old one gone.
    const std::string aside = path + ".replaced";
    const bool had = fs::exists(path, ec);
    if (had) {
        fs::remove_all(aside, ec);
        fs::rename(path, aside, ec);
        if (ec) throw IoError(fmt::format("{}: cannot replace ({})", path, ec.message()));
    }
    fs::rename(folder, path, ec);
    if (ec) {
        if (had) fs::rename(aside, path, ec);
        throw IoError(fmt::format("{}: cannot move {} there ({})", path, folder, ec.message()));
    }
    if (had) fs::remove_all(aside, ec);
}

BsdfTable MergeBsdfShards(const std::vector<std::string>& parts, const std::string& out) {
    if (parts.empty()) throw InvalidArgument("merge: no parts given");
    std::vector<BsdfFolderManifest> manifests;
    for (const std::string& part : parts) {
        if (!IsBsdfFolder(part)) {
            throw InvalidArgument(fmt::format(
                "merge: {} is not a BSDF folder (shards are the folders bsdfgen run --shard "
                "writes)",
                part));
        }
        manifests.push_back(ReadBsdfFolderManifest(part));
    }
    const BsdfFolderManifest& first = manifests.front();
    const std::size_t n = first.header.incident.size();
    std::vector<int> owner(n, -1);
    for (std::size_t p = 0; p < parts.size(); ++p) {
        const BsdfFolderManifest& m = manifests[p];
        std::vector<std::string> diff = CompareHeaders(m.header, first.header, parts.front());
        for (std::string& d : CompareRunSettings(m.settings, first.settings, parts.front())) {
            diff.push_back(d);
        }
        if (!diff.empty()) {
            throw InvalidArgument(fmt::format("merge: {} is not of the same run as {} ({})",
                                              parts[p], parts.front(), fmt::join(diff, "; ")));
        }
        if (!m.complete) {
            throw InvalidArgument(fmt::format(
                "merge: {} is unfinished ({} incident directions missing): finish it with its "
                "bsdfgen run command and --resume",
                parts[p], m.shard.Size(n) - m.present.size()));
        }
        for (const std::size_t k : m.present) {
            if (owner[k] >= 0) {
                throw InvalidArgument(
                    fmt::format("merge: incident direction {} is in both {} and {}", k,
                                parts[std::size_t(owner[k])], parts[p]));
            }
            owner[k] = static_cast<int>(p);
        }
    }
    std::vector<std::size_t> missing;
    for (std::size_t k = 0; k < n; ++k) {
        if (owner[k] < 0) missing.push_back(k);
    }
    if (!missing.empty()) {
        throw InvalidArgument(fmt::format(
            "merge: the parts hold {} of the run's {} incident directions; missing: {}{} (a "
            "shard not given?)",
            n - missing.size(), n,
            fmt::join(missing.begin(), missing.begin() + std::min<std::size_t>(missing.size(), 8),
                      ", "),
            missing.size() > 8 ? ", ..." : ""));
    }
    BsdfFolderWriter writer(out, first.header, first.settings, Shard{}, false);
    for (std::size_t k = 0; k < n; ++k) {
        const std::string& part = parts[std::size_t(owner[k])];
        std::error_code ec;
        fs::copy_file(BsdfFolderSliceFile(part, k), BsdfFolderSliceFile(out, k),
                      fs::copy_options::overwrite_existing, ec);
        if (ec) {
            throw IoError(fmt::format("{}: cannot copy {} ({})", out, BsdfFolderSliceFile(part, k),
                                      ec.message()));
        }
    }
    BsdfTable summary = first.header;
    summary.slices = ReadBsdfFolderTerms(out);
    std::string notes = first.header.metadata.notes;
    notes += fmt::format(
        "{}merged from {} shards by bsdfgen merge (the closing notes above are the first "
        "shard's; each shard's own are in its manifest)",
        notes.empty() ? "" : "\n", parts.size());
    summary.metadata.notes = notes;
    writer.Complete(summary);
    return summary;
}

}  // namespace microscatter::bsdf
