"""Running studies: the spec and its validation (spec), the journal of records (journal), the
runners (runners: the local pool, Dask), the results table (table). The analysis above them is
visp_active.analysis; visp_active.study's Study puts the two together."""
