// The recording library in one include: schema, writer, reader, copy, CSV export.
// Format: docs/recording-format.md.
#pragma once

#include "jumptrack/recording/csv_export.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/rows.hpp"
#include "jumptrack/recording/schema.hpp"
#include "jumptrack/recording/status.hpp"
#include "jumptrack/recording/writer.hpp"
