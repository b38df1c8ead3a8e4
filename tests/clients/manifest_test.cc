// Cohort manifest and directory listing, and the resume journal.
#include "clients/cohort/manifest.h"

#include <gtest/gtest.h>

#include "clients/cohort/journal.h"
#include "clients/io/input_error.h"
#include "tests/clients/reader_test_util.h"

namespace balance::clients {
namespace {

using testing::TempDir;

std::string ManifestError(const TempDir& dir, const std::string& text) {
  try {
    ReadManifest(dir.File("m.csv", text));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ManifestTest, ReadsColumnsInAnyOrderWithRelativeTrials) {
  TempDir dir;
  const std::string path = dir.File(
      "m.csv", "condition,pseudonym,trials,body_height_m,body_mass_kg\n"
               "eyes-closed,S01,\"a.csv; b.csv\",1.75,70.5\n"
               "# a comment\n"
               "eyes-open,S02,/abs/c.csv,,\n");
  const auto subjects = ReadManifest(path);
  ASSERT_EQ(subjects.size(), 2u);
  EXPECT_EQ(subjects[0].pseudonym, "S01");
  EXPECT_EQ(subjects[0].files, (std::vector<std::string>{dir.Path("a.csv"), dir.Path("b.csv")}));
  EXPECT_EQ(subjects[0].body_mass_kg, 70.5);
  EXPECT_EQ(subjects[0].body_height_m, 1.75);
  EXPECT_EQ(subjects[0].condition, "eyes-closed");
  EXPECT_EQ(subjects[1].files, (std::vector<std::string>{"/abs/c.csv"}));
  EXPECT_EQ(subjects[1].body_mass_kg, 0.0);
}

TEST(ManifestTest, ErrorsNameLineAndColumn) {
  TempDir dir;
  const std::string m = dir.Path("m.csv");
  EXPECT_EQ(ManifestError(dir, "pseudonym,files\n"),
            m + ": line 1, column 'trials': the header lacks this column "
                "(pseudonym,trials[,body_mass_kg,body_height_m,condition])");
  EXPECT_EQ(ManifestError(dir, "pseudonym,trials,age\n"), m + ": line 1, column 'age': unknown manifest column");
  EXPECT_EQ(ManifestError(dir, "pseudonym,trials\nS1,a.csv\nS1,b.csv\n"),
            m + ": line 3, column 'pseudonym': is a duplicate");
  EXPECT_EQ(ManifestError(dir, "pseudonym,trials\nS/1,a.csv\n"),
            m + ": line 2, column 'pseudonym': may hold only letters, digits, '.', '_' and '-'");
  EXPECT_EQ(ManifestError(dir, "pseudonym,trials,body_mass_kg\nS1,a.csv,70kg\n"),
            m + ": line 2, column 'body_mass_kg': is not a positive number");
  EXPECT_EQ(ManifestError(dir, "pseudonym,trials\nS1,a.csv,x\n"), m + ": line 2: has 3 fields, the header has 2");
}

TEST(ManifestTest, DirectoryOfSubjectFoldersAndFiles) {
  TempDir dir;
  dir.File("cohort/S02/t2.csv", "x");
  dir.File("cohort/S02/t1.csv", "x");
  dir.File("cohort/S01.csv", "x");
  dir.File("cohort/.hidden", "x");
  const auto subjects = ListCohortDirectory(dir.Path("cohort"));
  ASSERT_EQ(subjects.size(), 2u);
  EXPECT_EQ(subjects[0].pseudonym, "S01");
  EXPECT_EQ(subjects[1].pseudonym, "S02");
  EXPECT_EQ(subjects[1].files, (std::vector<std::string>{dir.Path("cohort/S02/t1.csv"), dir.Path("cohort/S02/t2.csv")}));
}

TEST(JournalTest, KeepsFinishedSubjectsAndIgnoresATornLine) {
  TempDir dir;
  const std::string path = dir.File("journal.jsonl",
                                    "{\"pseudonym\":\"S1\",\"status\":\"ok\",\"cache\":\"miss\"}\n"
                                    "{\"pseudonym\":\"S2\",\"status\":\"error\",\"code\":\"INVALID_ARGUMENT\"}\n"
                                    "{\"pseudonym\":\"S3\",\"sta");  // killed mid-write
  {
    Journal journal(path);
    ASSERT_EQ(journal.entries().size(), 2u);
    EXPECT_TRUE(journal.entries().at("S1").ok);
    EXPECT_FALSE(journal.entries().at("S2").ok);
    EXPECT_EQ(journal.entries().at("S2").code, "INVALID_ARGUMENT");
    journal.Record("S3", JournalEntry{true, ""}, "hit");
  }
  Journal reopened(path);
  EXPECT_EQ(reopened.entries().size(), 3u);
  EXPECT_TRUE(reopened.entries().at("S3").ok);
}

}  // namespace
}  // namespace balance::clients
