#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <string>

#include "TempDir.hpp"
#include "io/output/Xdmf.hpp"

namespace fs = std::filesystem;

namespace {

std::size_t occurrences(const std::string& text, const std::string& pattern) {
  std::size_t count = 0;
  for (auto pos = text.find(pattern); pos != std::string::npos; pos = text.find(pattern, pos + 1)) {
    ++count;
  }
  return count;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST_CASE("xdmf document for one snapshot is exactly as specified", "[output][xdmf]") {
  const lpm::SnapshotRecord record{"snapshot_00003.h5", 0.25, 12, 3, 7,
                                   {"id", "mass", "velocity", "material", "limiter_phi"}};
  CHECK(lpm::xdmf_document({record}) ==
        R"(<?xml version="1.0" encoding="utf-8"?>
<Xdmf Version="3.0">
  <Domain>
    <Grid Name="particles" GridType="Collection" CollectionType="Temporal">
      <Grid Name="snapshot_3" GridType="Uniform">
        <Time Value="0.25"/>
        <Topology TopologyType="Polyvertex" NumberOfElements="7" NodesPerElement="1">
          <DataItem Dimensions="7" DataType="Int" Precision="8" Format="HDF">snapshot_00003.h5:/topology/vertices</DataItem>
        </Topology>
        <Geometry GeometryType="XYZ">
          <DataItem Dimensions="7 3" DataType="Float" Precision="8" Format="HDF">snapshot_00003.h5:/particles/position</DataItem>
        </Geometry>
        <Attribute Name="position" AttributeType="Vector" Center="Node">
          <DataItem Dimensions="7 3" DataType="Float" Precision="8" Format="HDF">snapshot_00003.h5:/particles/position</DataItem>
        </Attribute>
        <Attribute Name="id" AttributeType="Scalar" Center="Node">
          <DataItem Dimensions="7" DataType="Int" Precision="8" Format="HDF">snapshot_00003.h5:/particles/id</DataItem>
        </Attribute>
        <Attribute Name="mass" AttributeType="Scalar" Center="Node">
          <DataItem Dimensions="7" DataType="Float" Precision="8" Format="HDF">snapshot_00003.h5:/particles/mass</DataItem>
        </Attribute>
        <Attribute Name="velocity" AttributeType="Vector" Center="Node">
          <DataItem Dimensions="7 3" DataType="Float" Precision="8" Format="HDF">snapshot_00003.h5:/particles/velocity</DataItem>
        </Attribute>
        <Attribute Name="material" AttributeType="Scalar" Center="Node">
          <DataItem Dimensions="7" DataType="Int" Precision="4" Format="HDF">snapshot_00003.h5:/particles/material</DataItem>
        </Attribute>
        <Attribute Name="limiter_phi" AttributeType="Scalar" Center="Node">
          <DataItem Dimensions="7" DataType="Float" Precision="8" Format="HDF">snapshot_00003.h5:/particles/limiter_phi</DataItem>
        </Attribute>
      </Grid>
    </Grid>
  </Domain>
</Xdmf>
)");
}

TEST_CASE("xdmf series lists every snapshot written, by relative path", "[output][xdmf]") {
  lpm::test::TempDir dir;
  lpm::Particles<2> p;
  for (int i = 0; i < 4; ++i) {
    p.push_back(lpm::Vec<2>(1.0 * i, 2.0 * i), lpm::Vec<2>(1.0, 0.0), 1.0, 1.0, 0.25, i, 0);
  }
  lpm::XdmfSeries series(dir.path());
  CHECK_FALSE(fs::exists(series.path()));
  const double times[] = {0.0, 0.1, 0.30000000000000004};
  for (int k = 0; k < 3; ++k) {
    const fs::path file = dir.path() / lpm::snapshot_file_name(k);
    series.add(lpm::write_snapshot<2>(file, p, {}, times[k], 10 * k, k, {}, {"velocity", "pressure"}));
  }
  CHECK(series.path() == dir.path() / "snapshots.xmf");
  CHECK(series.records().size() == 3);
  CHECK(dir.entries() == std::vector<std::string>{"snapshot_00000.h5", "snapshot_00001.h5",
                                                  "snapshot_00002.h5", "snapshots.xmf"});

  const std::string xmf = read_text(series.path());
  CHECK(xmf == lpm::xdmf_document(series.records()));
  CHECK(occurrences(xmf, "GridType=\"Uniform\"") == 3);
  CHECK(occurrences(xmf, "<Time ") == 3);
  CHECK(occurrences(xmf, "CollectionType=\"Temporal\"") == 1);
  CHECK(xmf.find("<Time Value=\"0\"/>") != std::string::npos);
  CHECK(xmf.find("<Time Value=\"0.10000000000000001\"/>") != std::string::npos);
  CHECK(xmf.find("<Time Value=\"0.30000000000000004\"/>") != std::string::npos);
  for (const char* name : {"snapshot_00000.h5", "snapshot_00001.h5", "snapshot_00002.h5"}) {
    // geometry, then the attributes position, id, mass, velocity, pressure
    CHECK(occurrences(xmf, std::string(">") + name + ":/particles/") == 6);
    CHECK(occurrences(xmf, std::string(">") + name + ":/topology/vertices<") == 1);
  }
  CHECK(occurrences(xmf, "AttributeType=\"Vector\"") == 6);
  CHECK(occurrences(xmf, "Dimensions=\"4 3\"") == 9);
  CHECK(xmf.find(dir.path().string()) == std::string::npos);
}

TEST_CASE("xdmf series into a missing directory throws", "[output][xdmf]") {
  lpm::test::TempDir dir;
  lpm::XdmfSeries series(dir.path() / "missing");
  CHECK_THROWS_WITH(series.add(lpm::SnapshotRecord{"snapshot_00000.h5", 0.0, 0, 0, 1, {}}),
                    Catch::Contains("snapshots.xmf") && Catch::Contains("does not exist"));
  CHECK(dir.entries().empty());
}
