"""`rocs serve`: the knowledge base over HTTP (see README.md in this folder)."""
