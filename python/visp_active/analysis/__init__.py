"""A study's analysis, above visp_active.studies: the summary (summary, its figure in figures), the
claims (claims), two studies compared (compare), the statistics (stats), the report page (report)
and the numbers written one way (text). It reads records and never runs a scenario."""
