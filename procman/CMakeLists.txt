# procman: filled in below
