// Must NOT compile under the flight rules (-fno-exceptions).
int checked(int x) {
  if (x < 0) throw 1;
  return x;
}
int main() { return checked(0); }
