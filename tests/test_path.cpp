// split_path: where a path's folder, stem and suffix begin, and the names
// derived from it (OUT_unwrapped.obj beside a lightmap).
#include <gtest/gtest.h>

#include "bake/lightmap_bake.h"
#include "core/path.h"

using namespace aobox;

namespace {

void expect_parts(const std::string& path, const std::string& folder, const std::string& stem,
                  const std::string& suffix) {
  PathParts p = split_path(path);
  EXPECT_EQ(p.folder, folder) << path;
  EXPECT_EQ(p.stem, stem) << path;
  EXPECT_EQ(p.suffix, suffix) << path;
  EXPECT_EQ(p.folder + p.name(), path) << path;  // the parts are the path
}

TEST(SplitPath, FolderStemSuffix) {
  expect_parts("meshes/bunny.obj", "meshes/", "bunny", ".obj");
  expect_parts("bunny.obj", "", "bunny", ".obj");
  expect_parts("/abs/dir/Cellar.EXR", "/abs/dir/", "Cellar", ".EXR");  // suffix as written
  expect_parts("x.tar.gz", "", "x.tar", ".gz");                        // only the last dot
}

TEST(SplitPath, DotsInFolderNamesAreNoSuffix) {
  expect_parts("v1.2/bunny", "v1.2/", "bunny", "");
  expect_parts("v1.2/bunny.ply", "v1.2/", "bunny", ".ply");
  expect_parts("./a.b/c.d/mesh", "./a.b/c.d/", "mesh", "");
  expect_parts("../mesh.obj", "../", "mesh", ".obj");
}

TEST(SplitPath, NoSuffix) {
  expect_parts("bunny", "", "bunny", "");
  expect_parts("dir/bunny", "dir/", "bunny", "");
  expect_parts("bunny.", "", "bunny", ".");  // a trailing dot is an empty suffix
  expect_parts("", "", "", "");
  expect_parts("dir/", "dir/", "", "");
}

TEST(SplitPath, HiddenFilesKeepTheirLeadingDot) {
  expect_parts(".hidden", "", ".hidden", "");
  expect_parts("dir/.hidden", "dir/", ".hidden", "");
  expect_parts("dir/.hidden.obj", "dir/", ".hidden", ".obj");
  expect_parts("..", "", "..", "");
  expect_parts("a/..", "a/", "..", "");
}

TEST(SplitPath, FolderOrDot) {
  EXPECT_EQ(split_path("out.ply").folder_or_dot(), ".");
  EXPECT_EQ(split_path("/out.ply").folder_or_dot(), "/");
  EXPECT_EQ(split_path("a/b/out.ply").folder_or_dot(), "a/b");
  EXPECT_EQ(split_path("a.b/out").folder_or_dot(), "a.b");
}

TEST(SplitPath, UnwrappedMeshBesideTheLightmap) {
  EXPECT_EQ(unwrapped_mesh_path("out/teapot.png"), "out/teapot_unwrapped.obj");
  EXPECT_EQ(unwrapped_mesh_path("v1.0/teapot"), "v1.0/teapot_unwrapped.obj");
  EXPECT_EQ(unwrapped_mesh_path("teapot.ao.exr"), "teapot.ao_unwrapped.obj");
  EXPECT_EQ(unwrapped_mesh_path("dir/.exr"), "dir/.exr_unwrapped.obj");
}

}  // namespace
