# shared test support (header-only)
