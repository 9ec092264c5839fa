# tools added as they exist
