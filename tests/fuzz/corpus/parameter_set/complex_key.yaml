? [safety, R]
: 1
