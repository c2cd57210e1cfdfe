#include "io/output/Xdmf.hpp"

#include <fmt/format.h>

#include "io/output/AtomicFile.hpp"

namespace lpm {

namespace {

// Names here come from our own field names and snapshot_NNNNN.h5, but extra field names are
// the caller's, so escape anyway.
std::string xml_escaped(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string data_item(const SnapshotRecord& r, const std::string& path, int components, bool integer, int bytes) {
  const std::string dims =
      components == 1 ? fmt::format("{}", r.particle_count) : fmt::format("{} {}", r.particle_count, components);
  return fmt::format(
      "<DataItem Dimensions=\"{}\" DataType=\"{}\" Precision=\"{}\" Format=\"HDF\">{}:{}</DataItem>", dims,
      integer ? "Int" : "Float", bytes, xml_escaped(r.file_name), xml_escaped(path));
}

std::string field_item(const SnapshotRecord& r, const std::string& dataset) {
  const SnapshotFieldLayout layout = snapshot_field_layout(dataset);
  return data_item(r, "/particles/" + dataset, layout.components, layout.integer, layout.bytes);
}

std::string attribute(const SnapshotRecord& r, const std::string& field) {
  const bool vector = snapshot_field_layout(field).components == 3;
  return fmt::format(
      "        <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">\n"
      "          {}\n"
      "        </Attribute>\n",
      xml_escaped(field), vector ? "Vector" : "Scalar", field_item(r, field));
}

}  // namespace

// XDMF 3 (ParaView's Xdmf3 reader, meshio's TimeSeriesReader). The positions are also an
// attribute: meshio's reader takes the geometry of the first grid only, and particles move.
std::string xdmf_document(const std::vector<SnapshotRecord>& records) {
  std::string out =
      "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      "<Xdmf Version=\"3.0\">\n"
      "  <Domain>\n"
      "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const SnapshotRecord& r : records) {
    out += fmt::format("      <Grid Name=\"snapshot_{}\" GridType=\"Uniform\">\n", r.index);
    out += fmt::format("        <Time Value=\"{:.17g}\"/>\n", r.time);
    out += fmt::format(
        "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\">\n"
        "          {}\n"
        "        </Topology>\n",
        r.particle_count, data_item(r, "/topology/vertices", 1, true, 8));
    out += fmt::format("        <Geometry GeometryType=\"XYZ\">\n          {}\n        </Geometry>\n",
                       field_item(r, "position"));
    out += attribute(r, "position");
    for (const std::string& field : r.fields)
      if (field != "position") out += attribute(r, field);
    out += "      </Grid>\n";
  }
  out +=
      "    </Grid>\n"
      "  </Domain>\n"
      "</Xdmf>\n";
  return out;
}

XdmfSeries::XdmfSeries(std::filesystem::path directory) : directory_(std::move(directory)) {}

XdmfSeries::XdmfSeries(std::filesystem::path directory, std::vector<SnapshotRecord> earlier)
    : directory_(std::move(directory)), records_(std::move(earlier)) {
  if (!records_.empty()) write_file_atomically(path(), xdmf_document(records_));
}

void XdmfSeries::add(SnapshotRecord record) {
  // The record stays even if the write fails: its snapshot exists, and the next add()
  // rewrites the whole index.
  records_.push_back(std::move(record));
  write_file_atomically(path(), xdmf_document(records_));
}

}  // namespace lpm
