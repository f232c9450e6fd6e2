# IDL types (issue 2)
