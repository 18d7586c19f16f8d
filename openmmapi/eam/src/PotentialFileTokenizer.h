#ifndef OPENMM_DENSITY_POTENTIAL_FILE_TOKENIZER_H_
#define OPENMM_DENSITY_POTENTIAL_FILE_TOKENIZER_H_

/* openmm-density: the words and numbers of a LAMMPS potential file, with line numbers.
 * Licensed under the MIT licence (see LICENSE). */

#include <fstream>
#include <string>
#include <vector>

namespace DensityPlugin {

/**
 * Reads a potential file the way LAMMPS' potential file reader does: comment lines are
 * skipped whole; elsewhere text after '#' is ignored and blank lines are skipped; a header
 * line may continue onto the next lines until it has enough words; a table is read line
 * by line until it has its number of values (values beyond that on its last line are
 * ignored, as LAMMPS ignores them, and counted: getNumIgnoredValues()).  Every problem
 * throws an OpenMMException naming the file, the line and what was expected; quoted file
 * text shows bytes that are neither printable ASCII nor UTF-8 as \xNN, so that the message is
 * valid UTF-8 (Python cannot show it otherwise).
 */
class PotentialFileTokenizer {
public:
    struct Word {
        std::string text;
        int line;
    };
    /** Open the file; an OpenMMException if it cannot be read. */
    explicit PotentialFileTokenizer(const std::string& path);
    /** Skip one line (a comment line of the header); what names it for the error at the end of the file. */
    void skipLine(const std::string& what);
    /** The words of the next non-blank line, joined with following lines until there are at least count. */
    std::vector<Word> nextWords(int count, const std::string& what);
    /** count numbers of a table, reading whole lines. */
    void nextTable(std::vector<double>& values, int count, const std::string& what);
    /** How many words the rest of the file holds (read to its end). */
    long long countRemainingWords();
    /** How many values nextTable() has ignored at the ends of tables' last lines. */
    long long getNumIgnoredValues() const;
    /** A word as a finite number in plain decimal notation (as LAMMPS accepts it). */
    double toDouble(const Word& w, const std::string& what) const;
    /** A word as an integer. */
    int toInt(const Word& w, const std::string& what) const;
    /** Throw an OpenMMException for the given line of the file. */
    [[noreturn]] void fail(int line, const std::string& message) const;
    /** Text for a message: quoted, control bytes and bytes that are not UTF-8 as \xNN. */
    static std::string quoted(const std::string& text);

private:
    const std::string& nextLine(const std::string& endMessage);
    void splitInto(const std::string& line, std::vector<Word>& words) const;
    std::string path;
    std::ifstream input;
    std::string current;
    int lineNumber;
    long long ignoredValues;
};

} // namespace DensityPlugin

#endif
