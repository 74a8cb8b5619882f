// The BSDF file of docs/formats/bsdf.md: a multi-part OpenEXR file through
// OpenImageIO. Part k = SliceIndex(incident, wavelength) is a W × 2H FLOAT
// image whose pixel (x, y) is bin y·W + x (upper hemisphere rows 0..H-1, lower
// rows H..2H-1), with channels "direct", "indirect" and "stderr" (and
// "coherent" from the wave-optics modes); its header
// holds the slice's numbers as JSON ("microscatter:slice") and part 0's header
// also the table's ("microscatter:table"). OpenEXR keeps every part's header
// at the start of the file and an offset table per part, so the summary reads
// headers only and one slice reads one part's chunks.
#include "microscatter/bsdf/file.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "file_internal.h"
#include "microscatter/bsdf/folder.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "table_internal.h"

namespace microscatter::bsdf {

namespace {

using nlohmann::json;

constexpr const char* kFormatName = "microscatter-bsdf";
constexpr int kFormatVersion = 1;
constexpr const char* kFormatAttribute = "microscatter:format";
constexpr const char* kVersionAttribute = "microscatter:version";
constexpr const char* kTableAttribute = "microscatter:table";
constexpr const char* kSliceAttribute = "microscatter:slice";
// The channels in the order they are written (OpenEXR stores them sorted by
// name, which this order already is); a reader looks them up by name.
constexpr const char* kChannelNames[3] = {"direct", "indirect", "stderr"};
// Written before them when the slices have it (modes WS and WM); optional.
constexpr const char* kCoherentChannel = "coherent";

std::string OiioMessage(std::string message) {
    while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) {
        message.pop_back();
    }
    std::replace(message.begin(), message.end(), '\n', ';');
    return message.empty() ? std::string("no details from OpenImageIO") : message;
}

std::string PartName(std::size_t incident_index, std::size_t wavelength_index) {
    return fmt::format("incident{}_wavelength{}", incident_index, wavelength_index);
}

// ---------------------------------------------------------------------------
// JSON out

json EnergyToJson(const EnergyTerms& e) {
    json out = json::object();
    for (const EnergyTermField& term : kEnergyTermFields) out[term.name] = e.*term.member;
    return out;
}

json IncidentToJson(const IncidentDirection& d) {
    return json{{"theta_deg", d.theta_deg}, {"phi_deg", d.phi_deg}, {"from_below", d.from_below}};
}

json TableToJson(const BsdfTable& table) {
    const BsdfMetadata& m = table.metadata;
    json incident = json::array();
    for (const IncidentDirection& d : table.incident) incident.push_back(IncidentToJson(d));
    return json{
        {"format", kFormatName},
        {"version", kFormatVersion},
        {"metadata",
         {{"generator", m.generator},
          {"created", m.created},
          {"command_line", m.command_line},
          {"geometry_source", m.geometry_source},
          {"geometry_hash", m.geometry_hash},
          {"triangle_count", m.triangle_count},
          {"tile_width_um", m.tile_width_um},
          {"tile_height_um", m.tile_height_um},
          {"height_um", m.height_um},
          {"material", m.material},
          {"material_description", m.material_description},
          {"mode", std::string(ModeName(m.mode))},
          {"boundary", std::string(BoundaryName(m.boundary))},
          {"backend", m.backend},
          {"seed", m.seed},
          {"max_depth", m.max_depth},
          {"normalisation", std::string(NormalisationName(m.normalisation))},
          {"achromatic", m.achromatic},
          {"notes", m.notes}}},
        {"grid", {{"width", table.grid.width}, {"height", table.grid.height}}},
        {"wavelengths_nm", table.wavelengths_nm},
        {"incident", incident},
        {"slices", table.slices.size()},
        {"bsdf_unit", "1/sr"},
    };
}

json SliceToJson(const Slice& s, std::size_t incident_index, std::size_t wavelength_index) {
    return json{{"incident_index", incident_index},
                {"wavelength_index", wavelength_index},
                {"incident", IncidentToJson(s.incident)},
                {"wavelength_nm", s.wavelength_nm},
                {"energy", EnergyToJson(s.energy)},
                {"energy_standard_error", EnergyToJson(s.energy_standard_error)},
                {"samples", s.samples},
                {"rays", s.rays},
                {"seconds", s.seconds},
                {"relative_error_dssf", s.relative_error_dssf},
                {"relative_error_peak", s.relative_error_peak},
                {"normalisation_factor", s.normalisation_factor},
                {"wave",
                 {{"coherent_reflected", s.wave.coherent_reflected},
                  {"coherent_transmitted", s.wave.coherent_transmitted},
                  {"masked_wave", s.wave.masked_wave},
                  {"masked_geometric", s.wave.masked_geometric},
                  {"lost", s.wave.lost()},
                  {"geometric_direct", s.wave.geometric_direct},
                  {"noise", s.wave.noise},
                  {"evaluations", s.wave.evaluations},
                  {"rays", s.wave.rays},
                  {"seconds", s.wave.seconds}}}};
}

// Compact JSON; bytes that are not UTF-8 (a command line can hold any) become
// U+FFFD rather than failing the write.
std::string Dump(const json& value) {
    return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

// ---------------------------------------------------------------------------
// JSON in: every access names the file, the attribute and the field.

class JsonReader {
  public:
    JsonReader(const std::string& path, std::string attribute)
        : path_(path), attribute_(std::move(attribute)) {}

    json Parse(const std::string& text) const {
        try {
            return json::parse(text);
        } catch (const json::exception& e) {
            throw Fail("", fmt::format("is not valid JSON ({})", e.what()));
        }
    }

    const json& Field(const json& object, const std::string& parent, const char* key) const {
        if (!object.is_object()) throw Fail(parent, "is not a JSON object");
        const auto it = object.find(key);
        if (it == object.end()) throw Fail(Join(parent, key), "is missing");
        return *it;
    }

    template <typename T>
    T Get(const json& object, const std::string& parent, const char* key) const {
        const json& value = Field(object, parent, key);
        const std::string field = Join(parent, key);
        if constexpr (std::is_same_v<T, bool>) {
            if (!value.is_boolean())
                throw Fail(field, fmt::format("is {}, not a boolean", value.dump()));
            return value.get<bool>();
        } else if constexpr (std::is_same_v<T, std::string>) {
            if (!value.is_string())
                throw Fail(field, fmt::format("is {}, not a string", value.dump()));
            return value.get<std::string>();
        } else if constexpr (std::is_same_v<T, double>) {
            if (!value.is_number())
                throw Fail(field, fmt::format("is {}, not a number", value.dump()));
            return value.get<double>();
        } else if constexpr (std::is_same_v<T, std::uint64_t>) {
            if (!value.is_number_unsigned()) {
                throw Fail(field, fmt::format("is {}, not an unsigned integer", value.dump()));
            }
            return value.get<std::uint64_t>();
        } else {
            static_assert(std::is_same_v<T, int>);
            if (!value.is_number_integer() || value.get<std::int64_t>() < -2147483647 ||
                value.get<std::int64_t>() > 2147483647) {
                throw Fail(field, fmt::format("is {}, not a 32-bit integer", value.dump()));
            }
            return static_cast<int>(value.get<std::int64_t>());
        }
    }

    DataError Fail(const std::string& field, const std::string& what) const {
        if (field.empty()) return DataError(fmt::format("{}: {} {}", path_, attribute_, what));
        return DataError(fmt::format("{}: {} field '{}' {}", path_, attribute_, field, what));
    }

    static std::string Join(const std::string& parent, const char* key) {
        return parent.empty() ? std::string(key) : parent + "." + key;
    }

  private:
    const std::string& path_;
    std::string attribute_;
};

EnergyTerms EnergyFromJson(const JsonReader& r, const json& object, const std::string& parent) {
    EnergyTerms e;
    for (const EnergyTermField& term : kEnergyTermFields) {
        e.*term.member = r.Get<double>(object, parent, term.name);
    }
    return e;
}

IncidentDirection IncidentFromJson(const JsonReader& r, const json& object,
                                   const std::string& parent) {
    IncidentDirection d;
    d.theta_deg = r.Get<double>(object, parent, "theta_deg");
    d.phi_deg = r.Get<double>(object, parent, "phi_deg");
    d.from_below = r.Get<bool>(object, parent, "from_below");
    return d;
}

// Parses an enumeration's name with its Parse function, turning its
// InvalidArgument (a bad value in the file) into a DataError naming the field.
template <typename Parse>
auto ParseName(const JsonReader& r, const json& object, const std::string& parent, const char* key,
               Parse parse) {
    const std::string name = r.Get<std::string>(object, parent, key);
    try {
        return parse(name);
    } catch (const InvalidArgument& e) {
        throw r.Fail(JsonReader::Join(parent, key), e.what());
    }
}

// The table's JSON to a BsdfTable with empty slices of the right count.
BsdfTable TableFromJson(const std::string& path, const std::string& text) {
    const JsonReader r(path, fmt::format("part 0 attribute {}", kTableAttribute));
    const json root = r.Parse(text);
    const std::string format = r.Get<std::string>(root, "", "format");
    if (format != kFormatName) {
        throw r.Fail("format", fmt::format("is '{}'; expected '{}'", format, kFormatName));
    }
    const int version = r.Get<int>(root, "", "version");
    if (version != kFormatVersion) {
        throw r.Fail("version",
                     fmt::format("is {}; this reader supports {}", version, kFormatVersion));
    }
    BsdfTable table;
    const json& m = r.Field(root, "", "metadata");
    BsdfMetadata& md = table.metadata;
    md.generator = r.Get<std::string>(m, "metadata", "generator");
    md.created = r.Get<std::string>(m, "metadata", "created");
    md.command_line = r.Get<std::string>(m, "metadata", "command_line");
    md.geometry_source = r.Get<std::string>(m, "metadata", "geometry_source");
    md.geometry_hash = r.Get<std::string>(m, "metadata", "geometry_hash");
    md.triangle_count = r.Get<std::uint64_t>(m, "metadata", "triangle_count");
    md.tile_width_um = r.Get<double>(m, "metadata", "tile_width_um");
    md.tile_height_um = r.Get<double>(m, "metadata", "tile_height_um");
    md.height_um = r.Get<double>(m, "metadata", "height_um");
    md.material = r.Get<std::string>(m, "metadata", "material");
    md.material_description = r.Get<std::string>(m, "metadata", "material_description");
    md.mode =
        ParseName(r, m, "metadata", "mode", [](const std::string& s) { return ParseMode(s); });
    md.boundary = ParseName(r, m, "metadata", "boundary",
                            [](const std::string& s) { return ParseBoundary(s); });
    md.backend = r.Get<std::string>(m, "metadata", "backend");
    md.seed = r.Get<std::uint64_t>(m, "metadata", "seed");
    md.max_depth = r.Get<int>(m, "metadata", "max_depth");
    md.normalisation = ParseName(r, m, "metadata", "normalisation",
                                 [](const std::string& s) { return ParseNormalisation(s); });
    md.achromatic = r.Get<bool>(m, "metadata", "achromatic");
    md.notes = r.Get<std::string>(m, "metadata", "notes");

    const json& grid = r.Field(root, "", "grid");
    table.grid.width = r.Get<int>(grid, "grid", "width");
    table.grid.height = r.Get<int>(grid, "grid", "height");

    const json& wavelengths = r.Field(root, "", "wavelengths_nm");
    if (!wavelengths.is_array()) throw r.Fail("wavelengths_nm", "is not an array");
    for (std::size_t w = 0; w < wavelengths.size(); ++w) {
        if (!wavelengths[w].is_number()) {
            throw r.Fail(fmt::format("wavelengths_nm[{}]", w),
                         fmt::format("is {}, not a number", wavelengths[w].dump()));
        }
        table.wavelengths_nm.push_back(wavelengths[w].get<double>());
    }
    const json& incident = r.Field(root, "", "incident");
    if (!incident.is_array()) throw r.Fail("incident", "is not an array");
    for (std::size_t k = 0; k < incident.size(); ++k) {
        table.incident.push_back(IncidentFromJson(r, incident[k], fmt::format("incident[{}]", k)));
    }
    const std::uint64_t slices = r.Get<std::uint64_t>(root, "", "slices");
    if (slices != table.incident.size() * table.wavelengths_nm.size()) {
        throw r.Fail("slices",
                     fmt::format("is {}; {} incident directions x {} wavelengths make {}", slices,
                                 table.incident.size(), table.wavelengths_nm.size(),
                                 table.incident.size() * table.wavelengths_nm.size()));
    }
    return table;
}

// One part's JSON into `slice` (its counts and energy terms), checking that
// the part is the slice the table expects there.
void SliceFromJson(const std::string& path, const std::string& part_name, const std::string& text,
                   std::size_t incident_index, std::size_t wavelength_index, Slice& slice) {
    const JsonReader r(path, fmt::format("part {} attribute {}", part_name, kSliceAttribute));
    const json root = r.Parse(text);
    const std::uint64_t k = r.Get<std::uint64_t>(root, "", "incident_index");
    const std::uint64_t w = r.Get<std::uint64_t>(root, "", "wavelength_index");
    if (k != incident_index || w != wavelength_index) {
        throw r.Fail("", fmt::format("describes slice (incident {}, wavelength {}); this part "
                                     "must hold slice (incident {}, wavelength {})",
                                     k, w, incident_index, wavelength_index));
    }
    slice.incident = IncidentFromJson(r, r.Field(root, "", "incident"), "incident");
    slice.wavelength_nm = r.Get<double>(root, "", "wavelength_nm");
    slice.energy = EnergyFromJson(r, r.Field(root, "", "energy"), "energy");
    slice.energy_standard_error =
        EnergyFromJson(r, r.Field(root, "", "energy_standard_error"), "energy_standard_error");
    slice.samples = r.Get<std::uint64_t>(root, "", "samples");
    slice.rays = r.Get<std::uint64_t>(root, "", "rays");
    slice.seconds = r.Get<double>(root, "", "seconds");
    slice.relative_error_dssf = r.Get<double>(root, "", "relative_error_dssf");
    slice.relative_error_peak = r.Get<double>(root, "", "relative_error_peak");
    slice.normalisation_factor = r.Get<double>(root, "", "normalisation_factor");
    // Files before the wave terms have none (all zero).
    if (root.contains("wave")) {
        const json& wave = r.Field(root, "", "wave");
        slice.wave.coherent_reflected = r.Get<double>(wave, "wave", "coherent_reflected");
        slice.wave.coherent_transmitted = r.Get<double>(wave, "wave", "coherent_transmitted");
        slice.wave.masked_wave = r.Get<double>(wave, "wave", "masked_wave");
        slice.wave.masked_geometric = r.Get<double>(wave, "wave", "masked_geometric");
        // Files before distributed runs do not record the stage's cost.
        for (const auto& [name, member] :
             {std::pair{"geometric_direct", &WaveTerms::geometric_direct},
              std::pair{"noise", &WaveTerms::noise},
              std::pair{"evaluations", &WaveTerms::evaluations},
              std::pair{"rays", &WaveTerms::rays}, std::pair{"seconds", &WaveTerms::seconds}}) {
            if (wave.contains(name)) slice.wave.*member = r.Get<double>(wave, "wave", name);
        }
    }
}

// ---------------------------------------------------------------------------
// Reading

// An open BSDF file: part 0 checked and the table's JSON parsed.
class BsdfReader {
  public:
    explicit BsdfReader(const std::string& path) : path_(path) {
        // Whether the file can be read at all is an IoError; whatever
        // OpenImageIO cannot make of a readable file is a DataError.
        {
            std::ifstream probe(path, std::ios::binary);
            if (!probe) throw IoError(fmt::format("{}: cannot open for reading", path));
        }
        input_ = OIIO::ImageInput::open(path);
        if (!input_) {
            throw DataError(fmt::format("{}: not a readable OpenEXR file ({})", path,
                                        OiioMessage(OIIO::geterror())));
        }
        if (std::string(input_->format_name()) != "openexr") {
            throw DataError(
                fmt::format("{}: not a BSDF file: a {} image (a microscatter BSDF file is OpenEXR)",
                            path, input_->format_name()));
        }
        const OIIO::ImageSpec& spec = input_->spec();
        const std::string format = spec.get_string_attribute(kFormatAttribute);
        if (format != kFormatName) {
            throw DataError(fmt::format(
                "{}: not a microscatter BSDF file (part 0 has {} = '{}'; expected '{}')", path,
                kFormatAttribute, format, kFormatName));
        }
        const int version = spec.get_int_attribute(kVersionAttribute, -1);
        if (version != kFormatVersion) {
            throw DataError(fmt::format("{}: BSDF file version {}; this reader supports {}", path,
                                        version, kFormatVersion));
        }
        const std::string text = spec.get_string_attribute(kTableAttribute);
        if (text.empty()) {
            throw DataError(fmt::format("{}: part 0 has no {} attribute", path, kTableAttribute));
        }
        table_ = TableFromJson(path, text);
        try {
            detail::ValidateTable(TableWithSlices(), false);
        } catch (const DataError& e) {
            throw DataError(fmt::format("{}: {}", path, e.what()));
        }
        // Every part must be there: the last one, and not one more.
        const int parts = static_cast<int>(table_.incident.size() * table_.wavelengths_nm.size());
        if (!input_->seek_subimage(parts - 1, 0) || input_->seek_subimage(parts, 0)) {
            int found = 0;
            while (input_->seek_subimage(found, 0)) ++found;
            throw DataError(fmt::format("{}: the file has {} parts; the table's {} slices need {}",
                                        path, found, parts, parts));
        }
        (void)input_->geterror();  // the failed seek's message
    }

    const BsdfTable& table() const { return table_; }

    // The table with its slices sized but empty (for ValidateTable).
    BsdfTable TableWithSlices() const {
        BsdfTable t = table_;
        t.slices.assign(t.incident.size() * t.wavelengths_nm.size(), Slice{});
        for (std::size_t k = 0; k < t.incident.size(); ++k) {
            for (std::size_t w = 0; w < t.wavelengths_nm.size(); ++w) {
                t.At(k, w).incident = t.incident[k];
                t.At(k, w).wavelength_nm = t.wavelengths_nm[w];
            }
        }
        return t;
    }

    // Slice (k, w): its header, and its bins when with_bins.
    Slice ReadSlice(std::size_t k, std::size_t w, bool with_bins) {
        const std::size_t part = table_.SliceIndex(k, w);
        const std::string part_name = PartName(k, w);
        if (!input_->seek_subimage(static_cast<int>(part), 0)) {
            throw DataError(fmt::format("{}: cannot read part {} ({})", path_, part_name,
                                        OiioMessage(input_->geterror())));
        }
        const OIIO::ImageSpec spec = input_->spec();
        const std::string text = spec.get_string_attribute(kSliceAttribute);
        if (text.empty()) {
            throw DataError(
                fmt::format("{}: part {} has no {} attribute", path_, part_name, kSliceAttribute));
        }
        Slice slice;
        SliceFromJson(path_, part_name, text, k, w, slice);
        const std::string where = fmt::format("part {}", part_name);
        if (slice.incident.theta_deg != table_.incident[k].theta_deg ||
            slice.incident.phi_deg != table_.incident[k].phi_deg ||
            slice.incident.from_below != table_.incident[k].from_below ||
            slice.wavelength_nm != table_.wavelengths_nm[w]) {
            throw DataError(fmt::format(
                "{}: {} is incident (theta {}, phi {}, from_below {}) at {} nm; the table lists "
                "(theta {}, phi {}, from_below {}) at {} nm",
                path_, where, slice.incident.theta_deg, slice.incident.phi_deg,
                slice.incident.from_below, slice.wavelength_nm, table_.incident[k].theta_deg,
                table_.incident[k].phi_deg, table_.incident[k].from_below,
                table_.wavelengths_nm[w]));
        }
        if (with_bins) ReadBins(spec, part, where, slice);
        try {
            detail::ValidateSlice(slice, table_.grid, where, with_bins);
        } catch (const DataError& e) {
            throw DataError(fmt::format("{}: {}", path_, e.what()));
        }
        return slice;
    }

  private:
    void ReadBins(const OIIO::ImageSpec& spec, std::size_t part, const std::string& where,
                  Slice& slice) {
        const int width = table_.grid.width;
        const int height = 2 * table_.grid.height;
        if (spec.width != width || spec.height != height || spec.depth != 1 || spec.x != 0 ||
            spec.y != 0) {
            throw DataError(fmt::format(
                "{}: {} is {} x {} pixels at ({}, {}); the {} x {} grid needs {} x {} at (0, 0)",
                path_, where, spec.width, spec.height, spec.x, spec.y, table_.grid.width,
                table_.grid.height, width, height));
        }
        int channel[3];
        for (int c = 0; c < 3; ++c) {
            channel[c] = spec.channelindex(kChannelNames[c]);
            if (channel[c] < 0) {
                throw DataError(fmt::format("{}: {} has no channel '{}' (it has: {})", path_, where,
                                            kChannelNames[c], fmt::join(spec.channelnames, ", ")));
            }
        }
        const std::size_t bins = table_.grid.bin_count();
        const int nchannels = spec.nchannels;
        std::vector<float> pixels(bins * static_cast<std::size_t>(nchannels));
        if (!input_->read_image(static_cast<int>(part), 0, 0, nchannels, OIIO::TypeDesc::FLOAT,
                                pixels.data())) {
            throw DataError(fmt::format("{}: cannot read the bins of {} ({})", path_, where,
                                        OiioMessage(input_->geterror())));
        }
        auto copy = [&](int c, std::vector<float>& target) {
            target.resize(bins);
            for (std::size_t b = 0; b < bins; ++b) {
                target[b] =
                    pixels[b * static_cast<std::size_t>(nchannels) + static_cast<std::size_t>(c)];
            }
        };
        std::vector<float>* targets[3] = {&slice.direct, &slice.indirect, &slice.standard_error};
        for (int c = 0; c < 3; ++c) copy(channel[c], *targets[c]);
        const int coherent = spec.channelindex(kCoherentChannel);
        if (coherent >= 0) copy(coherent, slice.coherent);
    }

    const std::string& path_;
    std::unique_ptr<OIIO::ImageInput> input_;
    BsdfTable table_;
};

BsdfTable ReadTable(const std::string& path, bool with_bins) {
    BsdfReader reader(path);
    BsdfTable table = reader.table();
    table.slices.clear();
    table.slices.reserve(table.incident.size() * table.wavelengths_nm.size());
    for (std::size_t k = 0; k < table.incident.size(); ++k) {
        for (std::size_t w = 0; w < table.wavelengths_nm.size(); ++w) {
            table.slices.push_back(reader.ReadSlice(k, w, with_bins));
        }
    }
    return table;
}

}  // namespace

void WriteBsdfFile(const std::string& path, const BsdfTable& table) {
    try {
        table.Validate();
    } catch (const DataError& e) {
        throw InvalidArgument(fmt::format("{}: cannot write the BSDF table: {}", path, e.what()));
    }
    const int width = table.grid.width;
    const int height = 2 * table.grid.height;
    const std::string table_json = Dump(TableToJson(table));
    std::vector<OIIO::ImageSpec> specs;
    specs.reserve(table.slices.size());
    for (std::size_t k = 0; k < table.incident.size(); ++k) {
        for (std::size_t w = 0; w < table.wavelengths_nm.size(); ++w) {
            const bool coherent = !table.At(k, w).coherent.empty();
            OIIO::ImageSpec spec(width, height, coherent ? 4 : 3, OIIO::TypeDesc::FLOAT);
            spec.channelnames.clear();
            if (coherent) spec.channelnames.emplace_back(kCoherentChannel);
            spec.channelnames.insert(spec.channelnames.end(), std::begin(kChannelNames),
                                     std::end(kChannelNames));
            // Lossless; the empty bins outside the unit disk compress to little.
            spec.attribute("compression", "zip");
            spec.attribute("oiio:subimagename", PartName(k, w));
            spec.attribute(kFormatAttribute, kFormatName);
            spec.attribute(kVersionAttribute, kFormatVersion);
            if (specs.empty()) spec.attribute(kTableAttribute, table_json);
            spec.attribute(kSliceAttribute, Dump(SliceToJson(table.At(k, w), k, w)));
            specs.push_back(std::move(spec));
        }
    }

    AtomicOutput out(path);
    auto output = OIIO::ImageOutput::create("openexr");
    if (!output) {
        throw IoError(fmt::format("{}: OpenImageIO has no OpenEXR writer ({})", path,
                                  OiioMessage(OIIO::geterror())));
    }
    if (!output->supports("multiimage")) {
        throw IoError(fmt::format("{}: this OpenImageIO cannot write multi-part OpenEXR", path));
    }
    // OpenEXR writes every part's header first, so all are given to open().
    if (!output->open(out.temp_path(), static_cast<int>(specs.size()), specs.data())) {
        throw IoError(fmt::format("{}: cannot write: {}", path, OiioMessage(output->geterror())));
    }
    std::vector<float> pixels(table.grid.bin_count() * 4);
    for (std::size_t part = 0; part < specs.size(); ++part) {
        if (part > 0 &&
            !output->open(out.temp_path(), specs[part], OIIO::ImageOutput::AppendSubimage)) {
            const std::string message = OiioMessage(output->geterror());
            output->close();
            throw IoError(fmt::format("{}: cannot write part {}: {}", path, part, message));
        }
        const Slice& slice = table.slices[part];
        const std::size_t n = slice.coherent.empty() ? 3 : 4, first = n - 3;
        for (std::size_t b = 0; b < table.grid.bin_count(); ++b) {
            if (first > 0) pixels[n * b] = slice.coherent[b];
            pixels[n * b + first] = slice.direct[b];
            pixels[n * b + first + 1] = slice.indirect[b];
            pixels[n * b + first + 2] = slice.standard_error[b];
        }
        if (!output->write_image(OIIO::TypeDesc::FLOAT, pixels.data())) {
            const std::string message = OiioMessage(output->geterror());
            output->close();
            throw IoError(fmt::format("{}: cannot write part {}: {}", path, part, message));
        }
    }
    if (!output->close()) {
        throw IoError(fmt::format("{}: cannot finish: {}", path, OiioMessage(output->geterror())));
    }
    output.reset();
    out.Commit();
}

std::string detail::TableJsonText(const BsdfTable& table) {
    json j = TableToJson(table);
    j["slices"] = table.incident.size() * table.wavelengths_nm.size();  // slices or not
    return Dump(j);
}

BsdfTable detail::TableFromJsonText(const std::string& path, const std::string& text) {
    return TableFromJson(path, text);
}

BsdfTable ReadBsdfFile(const std::string& path) {
    return IsBsdfFolder(path) ? detail::ReadFolderTable(path, true) : ReadTable(path, true);
}

BsdfTable ReadBsdfSummary(const std::string& path) {
    return IsBsdfFolder(path) ? detail::ReadFolderTable(path, false) : ReadTable(path, false);
}

Slice ReadBsdfSlice(const std::string& path, std::size_t incident_index,
                    std::size_t wavelength_index) {
    if (IsBsdfFolder(path)) return detail::ReadFolderSlice(path, incident_index, wavelength_index);
    BsdfReader reader(path);
    const BsdfTable& table = reader.table();
    if (incident_index >= table.incident.size() ||
        wavelength_index >= table.wavelengths_nm.size()) {
        throw InvalidArgument(fmt::format(
            "{}: no slice (incident {}, wavelength {}); the file has {} incident directions x {} "
            "wavelengths",
            path, incident_index, wavelength_index, table.incident.size(),
            table.wavelengths_nm.size()));
    }
    return reader.ReadSlice(incident_index, wavelength_index, true);
}

}  // namespace microscatter::bsdf
