#!/usr/bin/env python3
"""RIHS01 type hashes (REP-2011) of every IDL type under a folder, computed as rosidl does.

rosidl_generator_type_description (rosidl, Iron and later) turns each type into a
TypeDescription: the type's own IndividualTypeDescription {type_name, fields} plus the
descriptions of every type it references (transitively), sorted by type name. Each field is
{name, type: {type_id, capacity, string_capacity, nested_type_name}, default_value}. The hash
is SHA-256 over that dict with default_value removed, serialised by Python's json.dumps with
separators (', ', ': '), no indent, keys in insertion order, ensure_ascii; the string is
"RIHS01_" + the hex digest. type_id numbers are type_description_interfaces/msg/FieldType's:
the base type's id, +48 for a fixed array, +96 for a bounded and +144 for an unbounded sequence.
Constants and default values do not enter the hash.

This is our own implementation of that definition (no rosidl needed): a small parser for the
IDL subset our idl/ tree uses (modules, structs, consts, typedefs of arrays, sequence<T[, N]>,
string<N>, T name[N], annotations). Usage:

  type_hashes.py --header OUT.hpp IDL_ROOT     generated C++ table (build step)
  type_hashes.py --print IDL_ROOT [TYPE ...]   "<type> <hash>" lines (tests, debugging)
  type_hashes.py --json TYPE IDL_ROOT          the hashed TypeDescription JSON of one type
"""
import hashlib
import json
import os
import re
import sys

# type_description_interfaces/msg/FieldType.msg
BASE_IDS = {
    'int8': 2, 'uint8': 3, 'int16': 4, 'uint16': 5, 'int32': 6, 'uint32': 7, 'int64': 8,
    'uint64': 9, 'float': 10, 'double': 11, 'long double': 12, 'char': 13, 'wchar': 14,
    'boolean': 15, 'octet': 16, 'string': 17, 'wstring': 18,
    # FIXED_STRING 19 / FIXED_WSTRING 20: rosidl_parser has no fixed strings.
    'bounded_string': 21, 'bounded_wstring': 22,
}
NESTED_ID = 1
ARRAY_OFFSET, BOUNDED_SEQ_OFFSET, UNBOUNDED_SEQ_OFFSET = 48, 96, 144
# IDL spellings rosidl accepts for the same base types.
ALIASES = {'float32': 'float', 'float64': 'double', 'bool': 'boolean', 'byte': 'octet'}


class IdlError(Exception):
    pass


def tokenize(text, path):
    text = re.sub(r'//[^\n]*', '', text)
    text = re.sub(r'/\*.*?\*/', '', text, flags=re.S)
    lines = [ln for ln in text.split('\n') if not ln.lstrip().startswith('#')]
    text = '\n'.join(lines)
    tokens = re.findall(r'"(?:[^"\\]|\\.)*"|::|[A-Za-z_][A-Za-z_0-9]*|-?[0-9][0-9.eE+-]*|[{}<>\[\](),;=@]|\S',
                        text)
    return tokens


class Parser:
    """Collects struct definitions: {'pkg/kind/Name': [(field_name, type_dict), ...]}."""

    def __init__(self):
        self.structs = {}
        self.typedefs = {}

    def parse_file(self, path):
        with open(path, encoding='utf-8') as f:
            self.toks = tokenize(f.read(), path)
        self.i = 0
        self.path = path
        self.parse_scope([])

    def peek(self, k=0):
        return self.toks[self.i + k] if self.i + k < len(self.toks) else None

    def take(self, expected=None):
        t = self.peek()
        if t is None:
            raise IdlError(f'{self.path}: unexpected end of file')
        if expected is not None and t != expected:
            raise IdlError(f"{self.path}: expected '{expected}', got '{t}' (token {self.i})")
        self.i += 1
        return t

    def skip_annotations(self):
        while self.peek() == '@':
            self.take('@')
            self.take()
            if self.peek() == '(':
                depth = 0
                while True:
                    t = self.take()
                    depth += t == '('
                    depth -= t == ')'
                    if depth == 0:
                        break

    def parse_scope(self, scope):
        while self.peek() is not None and self.peek() != '}':
            self.skip_annotations()
            t = self.take()
            if t == 'module':
                name = self.take()
                self.take('{')
                self.parse_scope(scope + [name])
                self.take('}')
                self.take(';')
            elif t == 'struct':
                self.parse_struct(scope, self.take())
            elif t == 'const':
                while self.take() != ';':
                    pass
            elif t == 'typedef':
                ftype = self.parse_type(scope)
                name = self.take()
                if self.peek() == '[':
                    self.take('[')
                    ftype = dict(ftype, array=int(self.take()))
                    self.take(']')
                self.take(';')
                self.typedefs['::'.join(scope + [name])] = ftype
                self.typedefs[name] = ftype
            elif t == ';':
                continue
            else:
                raise IdlError(f"{self.path}: unexpected '{t}' in module {'::'.join(scope)}")

    def parse_type(self, scope):
        t = self.take()
        if t == 'sequence':
            self.take('<')
            inner = self.parse_type(scope)
            bound = 0
            if self.peek() == ',':
                self.take(',')
                bound = int(self.take())
            self.take('>')
            if 'array' in inner or 'seq' in inner:
                raise IdlError(f'{self.path}: nested sequences/arrays are not ROS 2 types')
            return dict(inner, seq=bound if bound else -1)
        if t in ('string', 'wstring'):
            cap = 0
            if self.peek() == '<':
                self.take('<')
                cap = int(self.take())
                self.take('>')
            return {'base': t, 'string_capacity': cap}
        if t in ('unsigned', 'long', 'short'):
            raise IdlError(f"{self.path}: '{t}' has no ROS 2 field type; use int32/uint32/...")
        name = t
        while self.peek() == '::':
            self.take('::')
            name += '::' + self.take()
        name = ALIASES.get(name, name)
        if name in BASE_IDS:
            return {'base': name}
        if name in self.typedefs:
            return dict(self.typedefs[name])
        parts = name.split('::')
        if len(parts) == 1:
            parts = scope + parts
        if len(parts) != 3:
            raise IdlError(f"{self.path}: type '{name}' is not pkg::msg::Type")
        return {'nested': '/'.join(parts)}

    def parse_struct(self, scope, name):
        if len(scope) != 2:
            raise IdlError(f'{self.path}: struct {name} must be inside module <pkg>::<msg|srv>')
        self.take('{')
        fields = []
        while self.peek() != '}':
            self.skip_annotations()
            ftype = self.parse_type(scope)
            fname = self.take()
            if self.peek() == '[':
                self.take('[')
                if 'array' in ftype or 'seq' in ftype:
                    raise IdlError(f'{self.path}: {name}.{fname}: arrays of arrays are not ROS 2 types')
                ftype = dict(ftype, array=int(self.take()))
                self.take(']')
            self.take(';')
            fields.append((fname, ftype))
        self.take('}')
        self.take(';')
        self.structs['/'.join(scope + [name])] = fields


def field_type(t):
    if 'nested' in t:
        base_id = NESTED_ID
    elif t['base'] in ('string', 'wstring') and t.get('string_capacity'):
        base_id = BASE_IDS['bounded_' + t['base']]
    else:
        base_id = BASE_IDS[t['base']]
    capacity = 0
    if 'array' in t:
        type_id, capacity = base_id + ARRAY_OFFSET, t['array']
    elif t.get('seq', 0) > 0:
        # capacity = an array's size or a bounded sequence's maximum size (rosidl's
        # field_type_capacity: has_maximum_size()).
        type_id, capacity = base_id + BOUNDED_SEQ_OFFSET, t['seq']
    elif t.get('seq', 0) < 0:
        type_id = base_id + UNBOUNDED_SEQ_OFFSET
    else:
        type_id = base_id
    return {
        'type_id': type_id,
        'capacity': capacity,
        'string_capacity': t.get('string_capacity', 0),
        'nested_type_name': t.get('nested', ''),
    }


def individual(structs, name):
    fields = structs[name]
    if not fields:
        # rosidl gives an empty message this one placeholder member.
        fields = [('structure_needs_at_least_one_member', {'base': 'uint8'})]
    return {'type_name': name,
            'fields': [{'name': n, 'type': field_type(t), 'default_value': ''} for n, t in fields]}


def full_description(structs, name):
    if name not in structs:
        raise IdlError(f'unknown type {name}')
    top = individual(structs, name)
    refs, queue = set(), [f['type']['nested_type_name'] for f in top['fields'] if f['type']['nested_type_name']]
    while queue:
        t = queue.pop()
        if t in refs:
            continue
        if t not in structs:
            raise IdlError(f'{name} references {t}, which no IDL file defines')
        refs.add(t)
        queue.extend(f['type']['nested_type_name'] for f in individual(structs, t)['fields']
                     if f['type']['nested_type_name'])
    return {'type_description': top,
            'referenced_type_descriptions': [individual(structs, r) for r in sorted(refs)]}


def hashable_json(desc):
    d = json.loads(json.dumps(desc))
    for f in d['type_description']['fields']:
        del f['default_value']
    for r in d['referenced_type_descriptions']:
        for f in r['fields']:
            del f['default_value']
    return json.dumps(d, skipkeys=False, ensure_ascii=True, check_circular=True, allow_nan=False,
                      indent=None, separators=(', ', ': '), sort_keys=False)


def rihs01(structs, name):
    return 'RIHS01_' + hashlib.sha256(hashable_json(full_description(structs, name)).encode('utf-8')).hexdigest()


def load_tree(root):
    p = Parser()
    # ROS 2 package layout only: <root>/<pkg>/{msg,srv}/*.idl (not the tests beside them).
    files = []
    for pkg in os.listdir(root):
        for kind in ('msg', 'srv'):
            d = os.path.join(root, pkg, kind)
            if os.path.isdir(d):
                files += [os.path.join(d, n) for n in os.listdir(d) if n.endswith('.idl')]
    for f in sorted(files):
        p.parse_file(f)
    return p.structs


def write_header(out, structs):
    lines = ['#pragma once',
             '// Generated by cmake/type_hashes.py from idl/: the RIHS01 type hash (REP-2011) of every',
             '// type, computed as rosidl_generator_type_description does. Do not edit.',
             '#include <cstring>', '',
             'namespace swarmsight::msgs {', '',
             'struct TypeHashEntry {',
             '  const char* ros_name;  ///< "pkg/msg/Type"',
             '  const char* rihs01;    ///< "RIHS01_<64 hex digits>"',
             '};', '',
             'inline constexpr TypeHashEntry kTypeHashes[] = {']
    for name in sorted(structs):
        lines.append(f'    {{"{name}", "{rihs01(structs, name)}"}},')
    lines += ['};', '',
              '/// The hash of a type by its ROS name, or nullptr for a type not in idl/.',
              'inline const char* type_hash(const char* ros_name) {',
              '  for (const auto& e : kTypeHashes)',
              '    if (std::strcmp(e.ros_name, ros_name) == 0) return e.rihs01;',
              '  return nullptr;',
              '}', '',
              '}  // namespace swarmsight::msgs', '']
    text = '\n'.join(lines)
    # Only touch the file when it changed, so an IDL edit that keeps every hash rebuilds nothing.
    if os.path.exists(out):
        with open(out, encoding='utf-8') as f:
            if f.read() == text:
                return
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out + '.tmp', 'w', encoding='utf-8') as f:
        f.write(text)
    os.replace(out + '.tmp', out)


def main(argv):
    try:
        if len(argv) >= 3 and argv[0] == '--header':
            write_header(argv[1], load_tree(argv[2]))
        elif len(argv) >= 2 and argv[0] == '--print':
            structs = load_tree(argv[1])
            for name in (argv[2:] or sorted(structs)):
                print(name, rihs01(structs, name))
        elif len(argv) == 3 and argv[0] == '--json':
            print(hashable_json(full_description(load_tree(argv[2]), argv[1])))
        else:
            print(__doc__, file=sys.stderr)
            return 2
    except (IdlError, OSError, ValueError) as e:
        print(f'type_hashes.py: {e}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
