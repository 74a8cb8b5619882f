// BSDF folders (docs/formats/bsdf.md, "BSDF folders"): the layout of tables
// too large for one file, and of every run while it is in progress. A folder
// holds `manifest.json` (the table's header and the settings of the run that
// fills it) and `incident/NNNNNN.exr`, one incident direction's slices (all
// wavelengths) as a BSDF file of its own, each written whole or not at all.
// So a run writes each direction as it finishes (memory bounded by a few
// slices), a killed run keeps every finished direction, one slice reads in
// milliseconds without touching the rest, and any OpenEXR tool opens a file.
// ReadBsdfFile, ReadBsdfSummary and ReadBsdfSlice (file.h) read a complete
// folder as they read a file.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "microscatter/bsdf/table.h"

namespace microscatter::bsdf {

// Which of a run's incident directions a run (or folder) computes: those with
// i % count == index (bsdfgen --shard K/N is index K-1 of count N).
struct Shard {
    std::size_t index = 0;
    std::size_t count = 1;
    bool Holds(std::size_t incident_index) const { return incident_index % count == index; }
    // How many of a run's n incident directions the shard holds.
    std::size_t Size(std::size_t n) const { return n / count + (index < n % count ? 1 : 0); }
    bool whole() const { return count == 1; }
};
// "K/N" with 1 <= K <= N (InvalidArgument naming the text otherwise).
Shard ParseShard(std::string_view text);

struct BsdfFolderManifest {
    BsdfTable header;  // metadata, grid, wavelengths, incident; no slices
    std::vector<RunSetting> settings;
    Shard shard;
    bool complete = false;
    std::vector<std::size_t> present;  // incident directions whose file is there, in order
    // Complete folders of a normalised table: every slice's factor, in slice
    // order (empty: all 1), so a reader can open the folder from this file.
    std::vector<double> normalisation_factors;
};

// A directory holding a manifest.json.
bool IsBsdfFolder(const std::string& path);
// IoError if unreadable, DataError naming the field if not a BSDF folder's manifest.
BsdfFolderManifest ReadBsdfFolderManifest(const std::string& path);
// The slices (their terms, no bins) of the directions on disk, in order,
// each checked against the manifest's header: what a run's closing notes are
// made from, finished or not. DataError naming a file that does not fit.
std::vector<Slice> ReadBsdfFolderTerms(const std::string& path);
// The file of incident direction k inside the folder.
std::string BsdfFolderSliceFile(const std::string& folder, std::size_t incident_index);

// The settings, named as the tool's options, in which two runs differ
// ("--samples: 100000 here, 200000 in FOLDER"); empty if none.
std::vector<std::string> CompareRunSettings(const std::vector<RunSetting>& here,
                                            const std::vector<RunSetting>& there,
                                            const std::string& there_name);

class BsdfFolderWriter {
  public:
    // resume false: creates `path` (IoError if anything is there). resume
    // true: opens the folder a run of the same header (geometry, grid,
    // wavelengths, incident directions) and settings began, InvalidArgument
    // listing what differs otherwise, and removes the temporary files a
    // killed write left.
    BsdfFolderWriter(std::string path, const BsdfTable& header, std::vector<RunSetting> settings,
                     Shard shard, bool resume);

    const std::string& path() const { return path_; }
    // The directions of this folder's shard that are not on disk yet, in order.
    std::vector<std::size_t> Missing() const;
    // One direction's slices (one per wavelength), atomically.
    void Write(std::size_t incident_index, const std::vector<Slice>& slices) const;
    // The manifest, now with the run's closing notes (summary.metadata) and
    // the slices' normalisation factors (summary.slices, bins not needed),
    // marked complete. InvalidArgument if a direction is still missing.
    void Complete(const BsdfTable& summary);

  private:
    void WriteManifest() const;
    std::string path_;
    BsdfTable header_;
    std::vector<RunSetting> settings_;
    Shard shard_;
    bool complete_ = false;
    std::vector<double> factors_;
};

enum class Layout { kAuto, kFile, kFolder };
std::string_view LayoutName(Layout layout);  // "auto", "file", "folder"
Layout ParseLayout(std::string_view name);
// kAuto: one file while the bins take at most kLayoutFileBytes in memory
// (a file is written whole, from memory), else a folder.
inline constexpr double kLayoutFileBytes = 1024.0 * 1024.0 * 1024.0;
Layout ResolveLayout(Layout layout, const BsdfTable& header);

// Puts the complete folder `folder` at `path` in the layout (not kAuto):
// kFolder renames it, kFile packs its slices into one BSDF file and removes
// the folder. What was at `path` is replaced only once the new result is whole.
void PublishBsdfFolder(const std::string& folder, const std::string& path, Layout layout);

// Joins the folders of one run's shards into a new complete folder `out`:
// InvalidArgument naming the part and what differs unless they are shards of
// the same run (header and settings) that together hold every direction once.
// Returns the header with every slice's terms (bins left out) for the notes.
BsdfTable MergeBsdfShards(const std::vector<std::string>& parts, const std::string& out);

}  // namespace microscatter::bsdf
