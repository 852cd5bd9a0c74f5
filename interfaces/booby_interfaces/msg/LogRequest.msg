# /booby/log_request: a log reader asks the world to replay /booby/log from a seq.
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
string node                # the reader's name
uint64 from_seq            # replay from this seq (JSON key `from`)
